"""Synthetic calibration problems with known ground truth, for the tests and the benchmarks."""
from .synthetic import INFO, MODALITY, NOMINAL, OPTICAL, PATTERN, cv2_project, make_synthetic, urdf_text

__all__ = ["INFO", "MODALITY", "NOMINAL", "OPTICAL", "PATTERN", "cv2_project", "make_synthetic", "urdf_text"]
