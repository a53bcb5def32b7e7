"""tol's own learners, one module each; each is declared, with its settings table, on
:data:`tol.learn.base.LEARNERS`, which imports its module on first lookup."""
