"""Plant and sensor emulator of the autonomous unicycle robot (pure Python, no ROS).

Public entry points: :class:`unicycle_plant.plant.Plant`,
:class:`unicycle_plant.plant.InitialCondition`, :class:`unicycle_plant.plant.PlantOptions`,
:class:`unicycle_plant.params.PlantParams`, :func:`unicycle_plant.params.load_plant_params`;
environment: :mod:`unicycle_plant.surfaces` (surface presets, tire pressure, ground map),
:mod:`unicycle_plant.disturbances` (pushes, sensor and actuator faults).
"""
