"""Configurations the six-DOF robot's tests share."""

FLUID_OFF = {
    "fin_hydro.drag_coefficient": 0.0, "fin_hydro.inertia_coefficient": 0.0,
    "body_hydro.drag_coefficient": 0.0, "body_hydro.lift_coefficient": 0.0,
    "body_hydro.moment_coefficient": 0.0, "body3d.pitch_moment_coefficient": 0.0,
    "body3d.roll_damping": 0.0, "body_hydro.added_mass_x": 0.0, "body_hydro.added_mass_y": 0.0,
    "body_hydro.added_inertia_z": 0.0, "joint.damping": 0.0, "actuator.damping": 0.0,
    "options.hinge_stops": "none", "options.coupling": "full"}
"""No fluid, no dissipation (the paper preset's hinge stops are spring-dampers: off too), the
multibody coupling: a conservative tree."""
