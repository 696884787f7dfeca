"""The simulator body: worlds, kinematics, lidars, people and the guide, scenarios, metrics."""
