"""The Hypothesis example counts of the whole suite, in one place.

Two profiles, registered here (tests/conftest.py imports this module before Hypothesis reads
``--hypothesis-profile``):

* ``ci`` (the default: ``make test`` and CI): the counts of ``CI_EXAMPLES``;
* ``fuzz`` (``make fuzz``, ``pytest --hypothesis-profile fuzz``): ``FUZZ_FACTOR`` times as many;
* ``quick``: a tenth of ci's, a first look while working on a change.

``SYMKIN_HYPOTHESIS_PROFILE=fuzz`` selects a profile too (for a plain ``pytest`` run). Every
property reads its count with ``examples(name)``, which scales ``CI_EXAMPLES[name]`` by the
loaded profile's ``max_examples`` (100, Hypothesis's own default, in ``ci``): a property
without its own ``max_examples`` follows the profile directly.
"""

from __future__ import annotations

import os

from hypothesis import settings

# examples per property under the ci profile
CI_EXAMPLES = {
    "documents": 200,  # tests/test_fuzz.py: hostile TOML documents (0.1 s each)
    "robots": 42,  # tests/test_fuzz.py: plausible robots end to end (1-5 s each), 6 per kind
    "urdf": 100,  # tests/urdf/test_fuzz_urdf.py: random URDFs against their geometry
    "equations": 150,  # tests/verify/test_doc_check.py: random equation text for verify-doc
}
FUZZ_FACTOR = 5  # make fuzz: five times CI's examples
_UNIT = 100  # the ci profile's max_examples: the unit examples() scales by

settings.register_profile("ci", max_examples=_UNIT)
settings.register_profile("fuzz", max_examples=FUZZ_FACTOR * _UNIT)
settings.register_profile("quick", max_examples=_UNIT // 10)
settings.load_profile(os.environ.get("SYMKIN_HYPOTHESIS_PROFILE", "ci"))


def examples(name: str) -> int:
    """The number of examples of property ``name`` under the loaded profile."""
    return max(1, CI_EXAMPLES[name] * settings().max_examples // _UNIT)
