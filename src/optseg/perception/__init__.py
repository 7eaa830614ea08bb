"""The robot's eyes: render the tabletop, track colour blobs with OpenCV, detect primitive actions and states."""
