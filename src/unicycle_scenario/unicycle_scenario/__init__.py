"""The experiment as data, no ROS: scenario files, setpoint timelines, pass criteria,
run parameters, config discovery, and the graph's topology."""
