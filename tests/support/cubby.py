"""Part extraction's first correction, shared by the tests of docs/method.md sections 17-18:
the taught path (Table 1 (c)) and the bar's first contact on the back of the right post."""

from __future__ import annotations

import numpy as np

from touchpath.method.contact import Contact
from touchpath.method.params import preset

# Part extraction's taught path (Table 1 (c)): a bar in a cubby, pulled out through a window.
X_TAUGHT = np.array(
    [
        [0.62, 0.1, 0.1, 0, 0, 0],
        [0.47, 0.04, 0.17, 0, 0, 0],
        [0.37, -0.3, 0.12, 0, 0, 0],
    ]
)
PARAMS = preset("part_extraction")
# The bar's long side pressed flat on the back of the right post, 6 cm from the start: pushed
# back into the cubby (+x, friction -z) and turned about -z (simulator, seed 0).
POST = Contact([0.565, 0.111, 0.136, 0, 0, 0], [18.95, 0.012, -3.778, -0.145, -0.123, -0.74])
