"""The bottom layer: what every other layer uses and that knows no robot.

``angles`` (the one place a periodic coordinate is wrapped), ``arith`` (interval and dual
arithmetic on numpy arrays), ``checks`` (the argument checks of the public entry points),
``files`` (atomic writes, output sets, fingerprints in files), ``fmt`` (numbers for people),
``heap``, ``parsing`` (numbers and points on the command line and in files), ``processes``
(the worker pool) and ``progress``.
"""
