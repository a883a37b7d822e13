"""SymPy's NumPy printer, adjusted for readable generated modules (``np.`` prefix, ``1/x``)."""

from __future__ import annotations

import sympy as sp
from sympy.printing.numpy import NumPyPrinter

from symkin.printing.code_printing import CodePrinting

__all__ = ["NumpyCodePrinter", "numpy_code"]


class NumpyCodePrinter(CodePrinting, NumPyPrinter):
    """Prints ``np.sin(x)`` (not ``numpy.sin``), and ``1/x`` / ``1/x**2`` for negative powers."""

    def __init__(self) -> None:
        super().__init__({"fully_qualified_modules": True, "allow_unknown_functions": False})

    def _module_format(self, fqn: str, register: bool = True) -> str:
        if fqn.startswith("numpy."):
            fqn = "np." + fqn[len("numpy."):]
        return super()._module_format(fqn, register)

    def _print_Pow(self, expr: sp.Pow, rational: bool = False) -> str:
        base, exp = expr.as_base_exp()
        if exp.is_Integer and exp < 0:
            denominator = self._print(sp.Pow(base, -exp, evaluate=False)) if exp != -1 \
                else self.parenthesize(base, sp.printing.precedence.PRECEDENCE["Pow"])
            return f"1/{denominator}"
        if exp == sp.Rational(1, 2):
            return f"np.sqrt({self._print(base)})"
        return super()._print_Pow(expr, rational=rational)


    def _print_Heaviside(self, expr: sp.Heaviside) -> str:
        # H(x) with H(0) = 1 (the only form symkin uses); np.where works on dask arrays too
        return f"np.where({self._print(expr.args[0])} >= 0, 1.0, 0.0)"


_PRINTER = NumpyCodePrinter()


def numpy_code(expr: sp.Expr) -> str:
    return _PRINTER.doprint(expr)
