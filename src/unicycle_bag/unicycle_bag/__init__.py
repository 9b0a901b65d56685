"""Recorder, bag writer and reader, recovery and replay of the unicycle robot."""
