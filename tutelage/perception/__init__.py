"""Sensors to detections: motion tracker, proprioception, head camera, tutor pose, saliency."""
