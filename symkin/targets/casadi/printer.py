"""Python expressions over CasADi (``ca.sin``, ``ca.if_else``), from SymPy's Python printer."""

from __future__ import annotations

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from symkin.printing.code_printing import CodePrinting

__all__ = ["CasadiCodePrinter", "casadi_code"]


class CasadiCodePrinter(CodePrinting, PythonCodePrinter):
    """Prints ``ca.sin(x)``, ``ca.atan2(y, x)``, ``ca.if_else(x >= 0, 1, 0)``; works for SX and
    MX symbols alike."""

    def __init__(self) -> None:
        super().__init__({"fully_qualified_modules": True})

    def _module_format(self, fqn: str, register: bool = True) -> str:
        if fqn.startswith("math."):
            fqn = "ca." + fqn[len("math."):]
        return super()._module_format(fqn, register)

    def _print_Heaviside(self, expr: sp.Heaviside) -> str:
        return f"ca.if_else({self._print(expr.args[0])} >= 0, 1, 0)"

    def _print_Pow(self, expr: sp.Pow, rational: bool = False) -> str:
        base, exp = expr.as_base_exp()
        if exp == sp.Rational(1, 2):
            return f"ca.sqrt({self._print(base)})"
        if exp.is_Integer and exp < 0:
            inner = sp.Pow(base, -exp, evaluate=False) if exp != -1 else base
            text = self._print(inner) if exp != -1 else self.parenthesize(
                base, sp.printing.precedence.PRECEDENCE["Pow"])
            return f"1/{text}" if exp == -1 else f"1/({text})"
        return super()._print_Pow(expr, rational=rational)

    def _print_Abs(self, expr: sp.Abs) -> str:
        return f"ca.fabs({self._print(expr.args[0])})"


_PRINTER = CasadiCodePrinter()


def casadi_code(expr: sp.Expr) -> str:
    return _PRINTER.doprint(expr)
