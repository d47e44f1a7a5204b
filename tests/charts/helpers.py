"""Checks shared by the chart tests: the pixel size of a figure and a PNG that holds a real chart."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg
import matplotlib.pyplot as plt
import numpy as np

from cavefrag.charts.sections import section_figsize

PSD_PIXELS = (825, 1200)  # (8.0 x 5.5 in) at 150 dpi


def section_pixels(x, z, radius, outline):
    width, height = section_figsize(x, z, radius, outline)
    return (int(150 * height), int(150 * width))  # matplotlib truncates


def assert_png(path, pixels):
    """The PNG exists, has the figure's pixel size and is not a single colour."""
    assert path.is_file()
    image = mpimg.imread(path)
    assert image.shape[:2] == pixels
    colours = np.unique(image.reshape(-1, image.shape[-1]), axis=0)
    assert len(colours) > 20
    assert float(image[..., :3].std()) > 0.01
    assert plt.get_fignums() == []  # the figure was closed
