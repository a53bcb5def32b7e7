"""The kernel: what every stage of tol stands on and that knows no robot.

Settings (:mod:`~tol.core.settings`), errors, text checked where it enters
(:mod:`~tol.core.text`) and printed where it leaves (:mod:`~tol.core.streams`), writing
files whole (:mod:`~tol.core.writing`), where tol keeps what it makes
(:mod:`~tol.core.places`) and what it ships (:mod:`~tol.core.shipped`), the registry of
replaceable parts (:mod:`~tol.core.registry`), what made a result
(:mod:`~tol.core.provenance`), progress lines and lazy exports. Nothing here imports a
domain package of tol (a test checks it), so every stage may import the kernel and the
kernel never runs back up the house.
"""
