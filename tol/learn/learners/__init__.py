"""tol's own learners, one module each: every module here registers its class on
:data:`tol.learn.base.LEARNERS` and is imported on the registry's first lookup, so a new
built-in learner is one new file in this folder."""
