"""The random seed of a run: one range for scenario files, the plant node and the core.

A seed drives the plant's one random generator (numpy PCG64: sensor noise, gyro bias
walk).  ROS 2 integer parameters are signed 64-bit, so the range is [0, 2^63 - 1].
"""

from __future__ import annotations

from .paramset import ParameterError

__all__ = ['SEED_MIN', 'SEED_MAX', 'check_seed']

SEED_MIN = 0
#: Largest seed: the largest ROS 2 integer parameter (int64).
SEED_MAX = 2**63 - 1


def check_seed(seed: object, name: str = 'seed') -> int:
    """``seed`` as an ``int`` in [:data:`SEED_MIN`, :data:`SEED_MAX`].

    :raises ParameterError: naming ``name``, the value and the range.
    """
    import numbers
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) \
            or not SEED_MIN <= int(seed) <= SEED_MAX:
        raise ParameterError(f'{name} = {seed!r}: expected an integer in '
                             f'[{SEED_MIN}, 2^63 - 1]')
    return int(seed)
