"""tests/feature_union.py, the `make lint` check that maturin's build of the extension reuses
the test build's crates: what it reports on made-up trees (the real one runs in `make lint`)."""

import feature_union

TEST_TREE = """\
serde v1.0.230|alloc,default,derive,std
serde v1.0.230|default,std
syn v2.0.119|default,full,visit
pyo3 v0.30.1|default,macros
ultraspine-env v0.1.0 (/work/env)|default
criterion v0.8.2|cargo_bench_support
"""


def test_the_same_features_with_pyo3s_extension_module_left_out_are_no_difference():
    extension = """\
serde v1.0.230|alloc,default,derive,std
serde v1.0.230 (*)|default,std
syn v2.0.119|default,full,visit
pyo3 v0.30.1|default,extension-module,macros
ultraspine-env v0.1.0 (/work/env)|default,extension-module
"""
    assert feature_union.feature_sets(extension)["serde v1.0.230"] == {
        frozenset({"alloc", "default", "derive", "std"}),
        frozenset({"default", "std"}),
    }
    assert feature_union.differences(TEST_TREE, extension) == {}


def test_a_missing_feature_on_either_side_names_the_crate_and_the_features():
    extension = """\
serde v1.0.230|alloc,default,derive,std
serde v1.0.230|default,std
syn v2.0.119|default,full,printing
pyo3 v0.30.1|default,macros
"""
    assert feature_union.differences(TEST_TREE, extension) == {
        "syn v2.0.119": (["default,full,visit"], ["default,full,printing"])
    }


def test_a_crate_built_for_the_host_and_the_target_in_one_build_and_once_in_the_other_differs():
    extension = "serde v1.0.230|alloc,default,derive,std\n"
    assert feature_union.differences(TEST_TREE, extension) == {"serde v1.0.230": (["default,std"], [])}
