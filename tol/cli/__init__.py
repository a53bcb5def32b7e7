"""The ``tol`` command line."""
