"""The robot seen: URDF, frames, dead reckoning and markers of the unicycle graph."""
