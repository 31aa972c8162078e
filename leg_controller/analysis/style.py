# Copyright 2026 The leg_controller Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""One look for every picture: leg colours, figure creation (headless Agg) and saving.

matplotlib is imported inside the functions, so importing this module (and the model core)
never needs it. Figures are :class:`matplotlib.figure.Figure` objects made without pyplot
(no global state, nothing left open), saved at a fixed size: ``width_in * dpi`` by
``height_in * dpi`` pixels exactly.
"""

import io
from pathlib import Path
from typing import Any, Dict, Tuple, Union

LEG_COLOURS: Dict[str, str] = {
    'L1': '#1f77b4', 'L2': '#2ca02c', 'L3': '#9467bd',
    'R1': '#d62728', 'R2': '#ff7f0e', 'R3': '#8c564b',
}
"""Colour of each leg in every figure (left legs cool, right legs warm)."""
OVERLAP_COLOUR = '#e41a1c'
"""Marks of overlapping (in-phase) swings."""
SHADE_COLOUR = '#bdbdbd'
"""Shaded excitation regions."""
DPI = 100
"""Dots per inch of every PNG (pixel size = inches * DPI)."""
PNG_COLOURS = 96
"""Palette size of the saved PNGs."""


def new_figure(width_in: float, height_in: float) -> Any:
    """Return an empty matplotlib Figure rendered by Agg (no pyplot, no display)."""
    import matplotlib
    matplotlib.use('Agg', force=False)
    from matplotlib.figure import Figure
    return Figure(figsize=(width_in, height_in), dpi=DPI)


def save_figure(fig: Any, path: Union[str, Path]) -> Path:
    """Save ``fig`` to ``path`` (.png or .svg, by suffix) and return the path.

    Raises:
        ValueError: the suffix is neither ``.png`` nor ``.svg``.

    """
    out = Path(path)
    suffix = out.suffix.lower()
    if suffix not in ('.png', '.svg'):
        raise ValueError(f'output file {str(out)!r} must end in .png or .svg')
    out.parent.mkdir(parents=True, exist_ok=True)
    if suffix == '.svg':
        fig.savefig(out, format='svg', dpi=DPI)
        return out
    # PNG: render with Agg, then store as an optimised palette image (a line plot has few
    # colours; this keeps the README pictures small without visible loss).
    from PIL import Image
    buffer = io.BytesIO()
    fig.savefig(buffer, format='png', dpi=DPI)
    buffer.seek(0)
    with Image.open(buffer) as image:
        palette = image.convert('RGB').quantize(colors=PNG_COLOURS)
        palette.save(out, format='PNG', optimize=True)
    return out


def figure_size_px(width_in: float, height_in: float) -> Tuple[int, int]:
    """Return the (width, height) in pixels of a figure of this size in inches."""
    return int(round(width_in * DPI)), int(round(height_in * DPI))
