"""Floats in the simplification passes (symkin.derivation.floats): a float's mask is the same
symbol every time (results cached across calls still apply) without a table that grows for
the life of the process, and unmasking evaluates each constant part once."""

from __future__ import annotations

import sympy as sp

from symkin.derivation import floats
from symkin.derivation.floats import FloatMask, with_masks, without_masks
from symkin.derivation.measure import operations

L = sp.Symbol("L", positive=True)


def test_equal_floats_have_equal_masks_and_distinct_floats_distinct_ones():
    a, b = sp.Float("0.1", 30), sp.Float("0.2", 30)
    assert FloatMask(a) == FloatMask(sp.Float("0.1", 30))
    assert hash(FloatMask(a)) == hash(FloatMask(sp.Float("0.1", 30)))
    assert FloatMask(a) != FloatMask(b) and FloatMask(a) != FloatMask(sp.Float("0.1", 15))
    assert FloatMask(a).value == a
    assert FloatMask(a) != sp.Dummy(FloatMask(a).name)  # never a user's symbol


def test_masks_sort_as_dummies_of_their_names():
    """Masking never changes the canonical order of terms (generated code depends on it)."""
    mask = FloatMask(sp.Float("0.5", 30))
    twin = sp.Dummy(mask.name)
    assert mask.class_key() == twin.class_key()
    for other in (sp.Symbol("x"), sp.Symbol("zz"), sp.Dummy("den0"), sp.Dummy("float_z"),
                  sp.Integer(2), sp.sin(L)):
        assert mask.compare(other) == twin.compare(other)
        assert (sp.default_sort_key(mask) < sp.default_sort_key(other)) == \
            (sp.default_sort_key(twin) < sp.default_sort_key(other))


def test_masked_and_back():
    expr = sp.Float("0.25", 30) * L + sp.Float("1.5", 30)
    masked = with_masks(expr)
    assert not masked.atoms(sp.Float) and len(masked.atoms(FloatMask)) == 2
    assert without_masks(masked) == expr
    assert operations(masked) == operations(expr)  # a masked constant prints as one number


def test_constant_parts_that_cancel_are_zero():
    c = sp.Float(sp.cos(sp.pi / 7).evalf(30), 30)
    s = sp.Float(sp.sin(sp.pi / 7).evalf(30), 30)
    masked = with_masks(L * (c * c + s * s) + with_masks(c) - with_masks(c))
    assert without_masks(masked) == L


def test_the_mask_cache_is_bounded():
    assert floats._mask.cache_info().maxsize == 4096
    before = floats._mask.cache_info().currsize
    with_masks(sum(sp.Float(i, 30) * L**i for i in range(1, 50)))
    assert before <= floats._mask.cache_info().currsize <= 4096
