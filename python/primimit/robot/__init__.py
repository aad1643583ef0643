"""The robot: the performer's via-points mapped onto the torso, the torso driven, exports.

Three stages, each a public module with its documented path at the package's top level:
``retarget`` (`primimit.retarget`: end-point via-points from the performer's body to the
robot's), ``actuation`` (`primimit.actuation`: the simulated torso under impedance control,
Sec. 5.5 of the paper, DESIGN.md section 6; the physics runs in Rust) and ``export``
(`primimit.export`: BVH, joint positions and the errors a person can look at).
"""
