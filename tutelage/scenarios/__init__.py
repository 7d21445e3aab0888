"""The simulated world: MuJoCo scene, tutor, scenario scripts and physical success checks."""
