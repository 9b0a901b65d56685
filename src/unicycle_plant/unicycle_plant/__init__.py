"""Plant and sensor emulator of the autonomous unicycle robot (pure Python, no ROS).

Public entry points: :class:`unicycle_plant.plant.Plant`,
:class:`unicycle_plant.plant.InitialCondition`, :class:`unicycle_plant.plant.PlantOptions`,
:class:`unicycle_plant.params.PlantParams`.  What it simulates of the environment: the
ground map (:mod:`unicycle_plant.surfaces`) and the scheduled disturbances and faults
(:mod:`unicycle_plant.disturbances`); the environment's data and validation (surface
presets, tire pressure, regions, events) are :mod:`unicycle_model.environment`.  The node
(:mod:`unicycle_plant.plant_node`) is the only module that imports ROS.
"""
