"""bayesteer: a Bayesian neural network steers a car from LIDAR ranges, and a
supervisor hands the wheel to a safety driver when the network is unsure.

The heavy lifting is in the Rust extension :mod:`bayesteer._core`; this
package adds the Gymnasium environment, plots and the paper reproduction.
"""

from bayesteer._core import __version__

__all__ = ["__version__"]
