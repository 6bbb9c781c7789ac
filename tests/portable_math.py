"""Which functions of a built binary call the platform's libm, and whether they may.

The product computes its elementary functions with ``ultraspine_core::math`` (core/src/math.rs
says why: glibc's sine, exponential and logarithm round differently from one CPU to the next).
clippy refuses the std functions in the workspace's own code; this checks the linked result,
dependencies included: every call of a libm elementary function in the binary, by the function
that makes it. Used by env/tests/test_portable_math.py (the extension module, by caller) and
fmu/tests/python/test_fmu_validate.py (the packaged FMU binaries, stripped: by imported
symbol); needs binutils' ``objdump``.

    python tests/portable_math.py path/to/lib.so   # prints the callers, exit 1 if any is not allowed
"""

import re
import subprocess
import sys
from pathlib import Path

# The libm functions whose results are not fixed by IEEE 754 (sqrt, fma, fabs, floor, fmod
# and the like are exact, the same on every implementation), double and float forms.
_ELEMENTARY = (
    "sin cos tan sincos asin acos atan atan2 sinh cosh tanh asinh acosh atanh "
    "exp exp2 exp10 expm1 log log2 log10 log1p pow hypot cbrt erf erfc tgamma lgamma"
).split()
ELEMENTARY = frozenset(_ELEMENTARY + [f + "f" for f in _ELEMENTARY])

# Callers that may stay, each with the reason its result does not depend on the platform.
ALLOWED = {
    # The non-symmetric cones (exponential, power) and the barrier functions of every cone,
    # which clarabel evaluates only in the line search it runs when a non-symmetric cone is
    # present; the product's QPs have zero and non-negative cones only.
    "clarabel::solver::core::cones::": "clarabel's non-symmetric cones and barriers, never used",
    "clarabel::solver::core::solver::Solver": "clarabel's barrier line search, non-symmetric cones only",
    # nalgebra's matrix exponential, in the legacy tcst2018 model's zero-order hold only: pow
    # and log2 pick the Padé degree and the scaling power (integer decisions), exp2 of an
    # integer is exact.
    "nalgebra::linalg::exp::": "matrix exponential of the legacy tcst2018 model: only its degree and scaling",
    # nalgebra's SVD, in the legacy tcst2018 model's MATLAB pinv only: glibc's hypot has one
    # implementation per glibc version on x86-64 (no CPU variants; unchanged with the FMA
    # variants masked), unlike sin, cos, exp, log and pow.
    "nalgebra::linalg::svd::": "the legacy tcst2018 model's MATLAB pinv: hypot, no CPU variants",
}

_FUNCTION = re.compile(r"^[0-9a-f]+ <(.*)>:$")
_GOT_REF = re.compile(r"# ([0-9a-f]+) ")
_PLT_CALL = re.compile(r"<([A-Za-z0-9_]+)@plt>")


def imported_elementary(path: Path) -> set[str]:
    """The elementary libm functions the binary imports (its undefined dynamic symbols): all
    a stripped binary, such as the packaged FMUs', still tells."""
    table = subprocess.run(["objdump", "-T", str(path)], capture_output=True, text=True, check=True).stdout
    names = {line.split()[-1].split("@")[0] for line in table.splitlines() if "*UND*" in line}
    return names & ELEMENTARY


def libm_callers(path: Path) -> dict[str, set[str]]:
    """``{libm function: {demangled caller, ...}}`` for every elementary libm function the
    binary imports, through the GOT (``call *...(%rip)``) or the PLT. Needs the symbol table:
    in a stripped binary every call is attributed to the nearest exported function."""
    relocs = subprocess.run(["objdump", "-R", str(path)], capture_output=True, text=True, check=True).stdout
    got: dict[int, str] = {}
    for line in relocs.splitlines():
        parts = line.split()
        if len(parts) == 3 and re.fullmatch(r"[0-9a-f]+", parts[0]):
            name = parts[2].split("@")[0]
            if name in ELEMENTARY:
                got[int(parts[0], 16)] = name
    disassembly = subprocess.run(
        ["objdump", "-d", "-C", "--no-show-raw-insn", str(path)], capture_output=True, text=True, check=True
    ).stdout
    callers: dict[str, set[str]] = {}
    function = "?"
    for line in disassembly.splitlines():
        m = _FUNCTION.match(line)
        if m:
            function = m.group(1)
            continue
        if function.endswith("@plt"):
            continue  # the PLT stub's own jump through the GOT slot, not a caller
        name = None
        g = _GOT_REF.search(line)
        if g and int(g.group(1), 16) in got:
            name = got[int(g.group(1), 16)]
        else:
            p = _PLT_CALL.search(line)
            if p and p.group(1) in ELEMENTARY:
                name = p.group(1)
        if name is not None:
            # Drop the symbol hash: `...::h0123456789abcdef`.
            callers.setdefault(name, set()).add(re.sub(r"::h[0-9a-f]{16}$", "", function))
    return callers


def reason_allowed(caller: str) -> str | None:
    """Why ``caller`` may call the platform libm, or None. A trait method's caller is
    demangled as ``<Type as Trait>::method``: the type decides."""
    subject = caller[1:] if caller.startswith("<") else caller
    for prefix, reason in ALLOWED.items():
        if subject.startswith(prefix):
            return reason
    return None


def disallowed(callers: dict[str, set[str]]) -> dict[str, set[str]]:
    """The calls of ``callers`` (:func:`libm_callers`' result) that :data:`ALLOWED` does not
    explain."""
    out = {}
    for name, found in callers.items():
        bad = {c for c in found if reason_allowed(c) is None}
        if bad:
            out[name] = bad
    return out


def disallowed_callers(path: Path) -> dict[str, set[str]]:
    """The calls :func:`libm_callers` finds in ``path`` that :data:`ALLOWED` does not explain."""
    return disallowed(libm_callers(path))


if __name__ == "__main__":
    status = 0
    for arg in sys.argv[1:]:
        for name, callers in sorted(libm_callers(Path(arg)).items()):
            for c in sorted(callers):
                reason = reason_allowed(c)
                status |= reason is None
                print(f"{name:8} {'ok  ' if reason else 'BAD '} {c}" + (f"  ({reason})" if reason else ""))
    sys.exit(status)
