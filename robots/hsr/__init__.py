"""The simulated HSR: manifest, MuJoCo scene, adapter and teachers."""
