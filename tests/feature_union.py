"""Whether maturin's build of the extension resolves every shared crate with the features that
`make test`'s one `cargo test --workspace` build gave it.

cargo compiles a crate once per feature set. The test build unifies the features of every
workspace member and of their dev-dependencies; maturin then builds ``ultraspine-env`` alone.
Any crate whose features differ between the two is compiled again for the extension, and with
it everything above it: a difference low in the graph (syn, serde) rebuilt the whole chain up
to our crates, 52 s of a fresh `make test`. env/Cargo.toml's feature union adds the features the
env build lacked; this check keeps it complete. The one difference by design is pyo3's
``extension-module`` (an extension leaves libpython unlinked, the test binaries link it), so
that feature is left out of the comparison: the crates it touches (pyo3's and ours that use
it) are the only ones maturin compiles.

    python3 tests/feature_union.py --workspace --exclude ...   # the test build's package
                                                              # selection (the Makefile's
                                                              # RUST_TEST_PACKAGES); lists the
                                                              # crates that differ, exit 1 if any
"""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# The test build (the packages it selects, with their dev-dependencies) and maturin's (`cargo
# rustc --features extension-module --manifest-path env/Cargo.toml --lib`).
TEST_BUILD_EDGES = ["-e", "normal,build,dev"]
EXTENSION_BUILD = ["-p", "ultraspine-env", "--features", "extension-module", "-e", "normal,build"]
BY_DESIGN = "extension-module"


def feature_sets(tree: str) -> dict[str, set[frozenset[str]]]:
    """``cargo tree --prefix none -f '{p}|{f}'`` output: each package's feature sets (a package
    built for the host and for the target may have two)."""
    sets: dict[str, set[frozenset[str]]] = {}
    for line in tree.splitlines():
        if "|" not in line:
            continue
        package, features = line.split("|", 1)
        package = package.removesuffix(" (*)").strip()
        sets.setdefault(package, set()).add(frozenset(f for f in features.split(",") if f and f != BY_DESIGN))
    return sets


def differences(test_tree: str, extension_tree: str) -> dict[str, tuple[list[str], list[str]]]:
    """Every package of the extension's build whose feature sets differ from the test build's:
    package -> (the feature sets only the test build has, those only the extension's has),
    each written as its comma-separated features."""
    test, extension = feature_sets(test_tree), feature_sets(extension_tree)

    def written(sets):
        return sorted(",".join(sorted(s)) for s in sets)

    return {
        package: (written(test[package] - sets), written(sets - test[package]))
        for package, sets in sorted(extension.items())
        if package in test and sets != test[package]
    }


def cargo_tree(args: list[str]) -> str:
    return subprocess.run(
        ["cargo", "tree", "--prefix", "none", "--no-dedupe", "-f", "{p}|{f}", *args],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout


def main(test_packages: list[str]) -> int:
    if not test_packages:
        print("usage: feature_union.py PACKAGE-SELECTION (cargo's, e.g. --workspace)", file=sys.stderr)
        return 2
    found = differences(cargo_tree([*test_packages, *TEST_BUILD_EDGES]), cargo_tree(EXTENSION_BUILD))
    for package, (only_test, only_extension) in found.items():
        print(f"{package}: feature sets of the test build only {only_test}, of the extension's only {only_extension}")
    if found:
        print(
            "maturin would compile these crates (and every crate above them) again: add the "
            "features to the feature union in env/Cargo.toml",
            file=sys.stderr,
        )
        return 1
    print("the extension's build shares every crate of the test build but pyo3's")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
