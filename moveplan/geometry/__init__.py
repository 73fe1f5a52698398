"""What holds at a pose, or over a box of poses, of one robot.

``charts`` (the functions a chart watches, decided on points and proven on boxes), ``pairs``
(which body pairs are checked), ``separation`` / ``separation3d`` (separation functions of
segments, capsules and polygons, with interval enclosures), ``collision`` / ``collision3d``
(float collision checks of bodies and obstacles, python-fcl in 3-D) and ``pose`` (every
configuration of a robot at one pose).
"""
