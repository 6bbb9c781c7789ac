"""Static checks of the packaged FMUs: fmpy validation, capability flags as each version
spells them, archive layout, the exported symbol set, the glibc floor, and no call of the
platform libm from the product's code."""

import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import portable_math  # the repository's tests/ (conftest.py puts it on the path)
import pytest
from fmpy.validation import validate_fmu
from fmu_helpers import CASES, fmu_path

FMI2_FUNCTIONS = """
fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate fmi2FreeInstance
fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode fmi2Terminate fmi2Reset
fmi2GetReal fmi2GetInteger fmi2GetBoolean fmi2GetString fmi2SetReal fmi2SetInteger fmi2SetBoolean
fmi2SetString fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate fmi2SerializedFMUstateSize
fmi2SerializeFMUstate fmi2DeSerializeFMUstate fmi2GetDirectionalDerivative
fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives fmi2DoStep fmi2CancelStep fmi2GetStatus
fmi2GetRealStatus fmi2GetIntegerStatus fmi2GetBooleanStatus fmi2GetStringStatus
fmi2EnterEventMode fmi2NewDiscreteStates fmi2EnterContinuousTimeMode fmi2CompletedIntegratorStep
fmi2SetTime fmi2SetContinuousStates fmi2GetDerivatives fmi2GetEventIndicators
fmi2GetContinuousStates fmi2GetNominalsOfContinuousStates
""".split()

FMI3_FUNCTIONS = """
fmi3GetVersion fmi3SetDebugLogging fmi3InstantiateModelExchange fmi3InstantiateCoSimulation
fmi3InstantiateScheduledExecution fmi3FreeInstance fmi3EnterInitializationMode
fmi3ExitInitializationMode fmi3EnterEventMode fmi3Terminate fmi3Reset
fmi3GetFloat32 fmi3GetFloat64 fmi3GetInt8 fmi3GetUInt8 fmi3GetInt16 fmi3GetUInt16 fmi3GetInt32
fmi3GetUInt32 fmi3GetInt64 fmi3GetUInt64 fmi3GetBoolean fmi3GetString fmi3GetBinary fmi3GetClock
fmi3SetFloat32 fmi3SetFloat64 fmi3SetInt8 fmi3SetUInt8 fmi3SetInt16 fmi3SetUInt16 fmi3SetInt32
fmi3SetUInt32 fmi3SetInt64 fmi3SetUInt64 fmi3SetBoolean fmi3SetString fmi3SetBinary fmi3SetClock
fmi3GetNumberOfVariableDependencies fmi3GetVariableDependencies fmi3GetFMUState fmi3SetFMUState
fmi3FreeFMUState fmi3SerializedFMUStateSize fmi3SerializeFMUState fmi3DeserializeFMUState
fmi3GetDirectionalDerivative fmi3GetAdjointDerivative fmi3EnterConfigurationMode
fmi3ExitConfigurationMode fmi3GetIntervalDecimal fmi3GetIntervalFraction fmi3GetShiftDecimal
fmi3GetShiftFraction fmi3SetIntervalDecimal fmi3SetIntervalFraction fmi3SetShiftDecimal
fmi3SetShiftFraction fmi3EvaluateDiscreteStates fmi3UpdateDiscreteStates
fmi3EnterContinuousTimeMode fmi3CompletedIntegratorStep fmi3SetTime fmi3SetContinuousStates
fmi3GetContinuousStateDerivatives fmi3GetEventIndicators fmi3GetContinuousStates
fmi3GetNominalsOfContinuousStates fmi3GetNumberOfEventIndicators fmi3GetNumberOfContinuousStates
fmi3EnterStepMode fmi3GetOutputDerivatives fmi3DoStep fmi3ActivateModelPartition
""".split()

# The newest glibc symbol version the binary may need: the glibc it was linked against
# (ULTRASPINE_FMU_GLIBC, the variable `cargo run -p xtask -- fmu` reads; `make fmu` and
# `make test-fmu-python` set 2.17, built by cargo-zigbuild), else the build machine's: on
# Debian 12 (glibc 2.36) GLIBC_2.35 (libm `hypot`). See fmu/README.md, Platform.
GLIBC_FLOOR = os.environ.get("ULTRASPINE_FMU_GLIBC") or None
GLIBC_MAX = tuple(int(x) for x in GLIBC_FLOOR.split(".")) if GLIBC_FLOOR else (2, 35)


def test_function_lists_are_complete():
    assert len(set(FMI2_FUNCTIONS)) == 44  # 34 co-simulation + 10 model exchange
    assert len(set(FMI3_FUNCTIONS)) == 75


@pytest.mark.parametrize("version,model", CASES)
def test_fmpy_validate_finds_no_problems(version, model):
    assert validate_fmu(fmu_path(version, model)) == []


@pytest.mark.parametrize("version,model", CASES)
def test_fmpy_validate_cli(version, model):
    r = subprocess.run(
        [sys.executable, "-m", "fmpy", "validate", fmu_path(version, model)], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stdout + r.stderr
    assert "No problems found." in r.stdout


@pytest.mark.parametrize("version,model", CASES)
def test_archive_layout(version, model):
    platform = "linux64" if version == "fmi2" else "x86_64-linux"
    with zipfile.ZipFile(fmu_path(version, model)) as z:
        names = set(z.namelist())
        assert all("\\" not in n for n in names)
        assert all(i.compress_type in (zipfile.ZIP_DEFLATED, zipfile.ZIP_STORED) for i in z.infolist())
        for required in [
            "modelDescription.xml",
            f"binaries/{platform}/{model}.so",
            "documentation/index.html",
            "documentation/licenses/license.txt",
            f"extra/org.ultraspine.reference/{model}_ref.csv",
        ]:
            assert required in names, required
        assert not any(n.startswith("binaries/") and platform not in n for n in names)


@pytest.mark.parametrize("version,model", CASES)
def test_capability_flags_spelled_per_version(version, model):
    with zipfile.ZipFile(fmu_path(version, model)) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    cs = root.find("CoSimulation").attrib
    me = root.find("ModelExchange").attrib
    assert cs["modelIdentifier"] == model and me["modelIdentifier"] == model
    if version == "fmi2":
        assert root.attrib["fmiVersion"] == "2.0"
        expected_true = [
            "canHandleVariableCommunicationStepSize",
            "canGetAndSetFMUstate",
            "canSerializeFMUstate",
            "providesDirectionalDerivative",
            "canNotUseMemoryManagementFunctions",
        ]
    else:
        assert root.attrib["fmiVersion"] == "3.0"
        expected_true = [
            "canHandleVariableCommunicationStepSize",
            "canGetAndSetFMUState",
            "canSerializeFMUState",
            "providesDirectionalDerivatives",
            "providesAdjointDerivatives",
        ]
    for flag in expected_true:
        assert cs.get(flag) == "true", flag
        if flag not in ("canHandleVariableCommunicationStepSize",):
            assert me.get(flag) == "true", flag
    assert cs["canBeInstantiatedOnlyOncePerProcess"] == "false"
    assert cs["needsExecutionTool"] == "false"
    assert root.find("DefaultExperiment") is not None


def _binary(tmp_path, version, model):
    platform = "linux64" if version == "fmi2" else "x86_64-linux"
    with zipfile.ZipFile(fmu_path(version, model)) as z:
        p = tmp_path / f"{model}.so"
        p.write_bytes(z.read(f"binaries/{platform}/{model}.so"))
    return p


@pytest.mark.parametrize("version,model", CASES)
def test_exported_symbols_are_exactly_the_fmi_functions(tmp_path, version, model):
    lib = _binary(tmp_path, version, model)
    r = subprocess.run(["nm", "-D", "--defined-only", str(lib)], capture_output=True, text=True, check=True)
    symbols = {line.split()[-1] for line in r.stdout.splitlines() if line.split()[1] in "TtWwDdBbRr"}
    assert symbols == set(FMI2_FUNCTIONS) | set(FMI3_FUNCTIONS), symbols ^ (set(FMI2_FUNCTIONS) | set(FMI3_FUNCTIONS))


@pytest.mark.parametrize("version,model", CASES[:1])
def test_glibc_floor_and_needed_libraries(tmp_path, version, model, record_property):
    lib = _binary(tmp_path, version, model)
    r = subprocess.run(["objdump", "-T", str(lib)], capture_output=True, text=True, check=True)
    versions = {tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_([0-9.]+)", r.stdout)}
    newest = max(versions)
    record_property("glibc", ".".join(map(str, newest)))
    print(f"binary needs GLIBC_{'.'.join(map(str, newest))}")
    assert newest <= GLIBC_MAX, f"needs GLIBC_{'.'.join(map(str, newest))}, floor {GLIBC_MAX}"
    d = subprocess.run(["readelf", "-d", str(lib)], capture_output=True, text=True, check=True).stdout
    needed = set(re.findall(r"Shared library: \[([^\]]+)\]", d))
    # glibc's own libraries (before 2.34 libpthread and libdl were separate, so a binary linked
    # against 2.17 names them) and, in a native build, libgcc_s; nothing else.
    glibc = {"libc.so.6", "libm.so.6", "libpthread.so.0", "libdl.so.2", "ld-linux-x86-64.so.2"}
    assert needed <= glibc | {"libgcc_s.so.1"}, needed


# The elementary libm functions clarabel's exponential and power cones need (log, exp, pow):
# the FMU never builds those cones, and its own code computes with ultraspine_core::math.
CLARABEL_CONES_LIBM = {"log", "exp", "pow"}


@pytest.mark.parametrize("version,model", CASES)
def test_the_binary_imports_no_platform_libm_function_the_product_could_call(tmp_path, version, model):
    """glibc's sine, exponential and logarithm round differently from one CPU (and glibc) to
    the next (core/src/math.rs): the FMU computes with the portable ones. The packaged binary
    is stripped, so this checks what it imports: nothing but the functions of clarabel's cones
    (the extension's test, env/tests/test_portable_math.py, names every caller of those in the
    same core and clarabel code)."""
    lib = _binary(tmp_path, version, model)
    imported = portable_math.imported_elementary(lib)
    assert imported <= CLARABEL_CONES_LIBM, imported - CLARABEL_CONES_LIBM
