"""Standing on the ground and leaving it, shared by the jumpers with a foot.

* ``envs.ground.chipmunk``: the bridge that lets compiled step loops call Chipmunk directly.
* ``envs.ground.contact``: the toe pin, the heel stop, the solver settings and the ground
  reaction from the bodies' momentum change.
* ``envs.ground.lift_off``: the toe pin's pull after the interpolated lift-off, given back.
"""
