"""The ankle-only jumper of Zajac, Wicke & Levine (1984): two segments, one plantarflexor.

``envs.ankle.params`` (the model's data), ``envs.ankle.actuator`` (torque models A, B, C),
``envs.ankle.simulator`` (pymunk, no gymnasium), ``envs.ankle.env`` (``AnkleJump-v0``).
"""
