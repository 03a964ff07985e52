"""Tests of softslip.robot.validation: the URDF checks that neither yourdfpy nor Pinocchio make."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from softslip.errors import ModelError, ParameterError, SoftslipError, URDFError
from softslip.robot import validation
from softslip.robot.validation import (
    URDFFrameError,
    URDFGeometryError,
    URDFInertialError,
    URDFJointError,
    URDFNumericError,
    URDFStructureError,
    URDFSyntaxError,
    validate_urdf,
)

HERE = Path(__file__).resolve().parent
CORPUS = HERE / "bad_urdfs"
GOOD = CORPUS / "good.urdf"
MODELS = HERE.parents[1] / "models"

# file -> (validate_urdf keyword arguments, exception class, phrases the message must contain).
# The file path is checked for every case in addition to these phrases.
BAD: dict[str, tuple[dict, type[URDFError], list[str]]] = {
    "bad_xml.urdf": ({}, URDFSyntaxError, ["not well-formed XML", "mismatched tag", "line 20"]),
    "missing_parent.urdf": (
        {},
        URDFStructureError,
        ["joint 'joint2'", "parent link 'link_one' does not exist", "must name a <link>"],
    ),
    "negative_mass.urdf": (
        {},
        URDFInertialError,
        ["link 'l2'", "mass must be a finite number > 0 kg", "'-0.1'"],
    ),
    "nan_mass.urdf": (
        {},
        URDFInertialError,
        ["link 'l2'", "mass must be a finite number > 0 kg", "'nan'"],
    ),
    "zero_mass.urdf": (
        {},
        URDFInertialError,
        ["link 'l2'", "mass must be a finite number > 0 kg", "value='0'"],
    ),
    "negative_eigenvalue_inertia.urdf": (
        {},
        URDFInertialError,
        ["link 'l2'", "positive semi-definite", "eigenvalues", "ixy=0.0002"],
    ),
    "triangle_violation.urdf": (
        {},
        URDFInertialError,
        ["link 'l2'", "triangle inequality", "I_a + I_b >= I_c", "0.0003"],
    ),
    "zero_axis.urdf": (
        {},
        URDFJointError,
        ["joint 'joint2'", "axis must be a unit vector", "'0 0 0'", "norm 0"],
    ),
    "non_unit_axis.urdf": (
        {},
        URDFJointError,
        ["joint 'joint2'", "axis must be a unit vector", "'0 2 0'", "norm 2"],
    ),
    "missing_tip.urdf": (
        {"tip_frame": "tip"},
        URDFFrameError,
        ["'tip'", "no link named 'tip'", "must be the name of a link", "'tip_link'"],
    ),
    "joint_cycle.urdf": (
        {},
        URDFStructureError,
        ["'joint2', 'joint3', 'loop'", "cycle", "must form a tree"],
    ),
    "two_parents.urdf": (
        {},
        URDFStructureError,
        ["link 'l3'", "at most one joint", "'joint3', 'extra'"],
    ),
    "reversed_limits.urdf": (
        {},
        URDFJointError,
        ["joint 'joint2'", "lower must be <= upper", "lower=1 > upper=-1"],
    ),
    "negative_effort.urdf": (
        {},
        URDFJointError,
        ["joint 'joint2'", "effort must be a finite number >= 0 N m", "'-10'"],
    ),
    "nan_visual_origin.urdf": (
        {},
        URDFGeometryError,
        ["link 'l1'", "<visual>", "origin xyz must be 3 finite numbers", "'0 0 NaN'"],
    ),
    "inf_geometry.urdf": (
        {},
        URDFGeometryError,
        ["link 'tip'", "sphere radius must be a finite number >= 0 m", "'inf'"],
    ),
}


def _variant(tmp_path: Path, old: str, new: str, name: str = "variant.urdf") -> Path:
    """good.urdf with the first occurrence of ``old`` replaced by ``new``, written to tmp_path."""
    text = GOOD.read_text()
    assert old in text, f"{old!r} is not in good.urdf"
    out = tmp_path / name
    out.write_text(text.replace(old, new, 1))
    return out


L2_INERTIA = 'ixx="8.33e-05" iyy="8.33e-05" izz="1e-06" ixy="0" ixz="0" iyz="0"'


def _with_l2_inertia(tmp_path: Path, **entries: float) -> Path:
    full = {"ixx": 0.0, "iyy": 0.0, "izz": 0.0, "ixy": 0.0, "ixz": 0.0, "iyz": 0.0, **entries}
    attrs = " ".join(f'{k}="{v!r}"' for k, v in full.items())
    return _variant(tmp_path, L2_INERTIA, attrs)


# ---------------------------------------------------------------------------------- corpus


def test_good_file_validates() -> None:
    validate_urdf(GOOD)
    validate_urdf(str(GOOD), tip_frame="tip", n_actuated=3)
    validate_urdf(GOOD, tip_frame="tip", n_actuated=3, base_link="base")


def test_every_corpus_file_is_tested() -> None:
    on_disk = {p.name for p in CORPUS.glob("*.urdf")} - {"good.urdf"}
    assert on_disk == set(BAD)


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_file_is_rejected(name: str) -> None:
    kwargs, cls, phrases = BAD[name]
    path = CORPUS / name
    with pytest.raises(cls) as info:
        validate_urdf(path, **kwargs)
    msg = str(info.value)
    assert type(info.value) is cls
    assert str(path) in msg and name in msg
    for phrase in phrases:
        assert phrase in msg, f"{phrase!r} not in {msg!r}"


@pytest.mark.parametrize("name", sorted(BAD))
def test_pinocchio_is_never_reached(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """validate_urdf raises before anything of Pinocchio is called (and never calls it)."""
    pin = pytest.importorskip("pinocchio")
    calls: list[str] = []
    for fn in ("buildModelFromUrdf", "buildModelsFromUrdf", "buildGeomFromUrdf"):
        if hasattr(pin, fn):
            monkeypatch.setattr(pin, fn, lambda *a, _fn=fn, **k: calls.append(_fn))
    kwargs, cls, _ = BAD[name]
    with pytest.raises(cls):
        validate_urdf(CORPUS / name, **kwargs)
    assert calls == []


def test_validation_module_does_not_import_pinocchio() -> None:
    tree = ast.parse(Path(validation.__file__).read_text())
    imported: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imported |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            imported.add(node.module.split(".")[0])
    assert "pinocchio" not in imported and "pin" not in imported


# ------------------------------------------------------------------------------ real models


def test_paper_finger_validates() -> None:
    validate_urdf(MODELS / "three_link_soft_finger.urdf", tip_frame="tip", n_actuated=3)
    validate_urdf(MODELS / "three_link_soft_finger.urdf", tip_frame="tip", base_link="base_link")


def test_box_validates() -> None:
    validate_urdf(MODELS / "box.urdf", n_actuated=3)
    validate_urdf(MODELS / "box.urdf", tip_frame="box", n_actuated=3, base_link="world")


def test_finger_edu_validates() -> None:
    erd = pytest.importorskip("example_robot_data")
    from example_robot_data.robots_loader import FingerEduLoader

    rel = f"{FingerEduLoader.path}/robots/{FingerEduLoader.urdf_filename}"
    path = Path(erd.getModelPath(rel)) / rel  # getModelPath gives the robots/ folder
    assert path.is_file()
    validate_urdf(path, tip_frame="finger_tip_link", n_actuated=3)
    with pytest.raises(URDFFrameError, match="n_actuated=2"):
        validate_urdf(path, tip_frame="finger_tip_link", n_actuated=2)


# ------------------------------------------------------------------------ inertia boundaries


def test_thin_rod_inertia_is_legal(tmp_path: Path) -> None:
    m, length = 0.2, 0.2
    rod = m * length**2 / 12
    validate_urdf(_with_l2_inertia(tmp_path, ixx=rod, iyy=rod, izz=0.0))
    validate_urdf(_with_l2_inertia(tmp_path, ixx=0.0, iyy=rod, izz=rod))


def test_rotated_rod_inertia_is_legal(tmp_path: Path) -> None:
    # a rod along (1, 1, 0) / sqrt(2): I = I_perp (E - u u^T)
    i = 1e-3
    validate_urdf(_with_l2_inertia(tmp_path, ixx=i / 2, iyy=i / 2, izz=i, ixy=-i / 2))


def test_flat_plate_equality_is_legal_and_just_beyond_is_not(tmp_path: Path) -> None:
    validate_urdf(_with_l2_inertia(tmp_path, ixx=1e-4, iyy=2e-4, izz=3e-4))
    with pytest.raises(URDFInertialError, match="triangle inequality"):
        validate_urdf(_with_l2_inertia(tmp_path, ixx=1e-4, iyy=2e-4, izz=3e-4 * (1 + 1e-6)))


def test_eigenvalue_tolerance(tmp_path: Path) -> None:
    validate_urdf(_with_l2_inertia(tmp_path, ixx=1e-4, iyy=1e-4, izz=-1e-13))
    with pytest.raises(URDFInertialError, match="positive semi-definite"):
        validate_urdf(_with_l2_inertia(tmp_path, ixx=1e-4, iyy=1e-4, izz=-1e-9))


def test_nan_inertia_entry(tmp_path: Path) -> None:
    path = _variant(tmp_path, 'izz="1e-06" ixy="0"', 'izz="1e-06" ixy="NaN"')
    with pytest.raises(URDFInertialError, match=r"inertia ixy must be a finite number \(kg m\^2\)"):
        validate_urdf(path)


# ---------------------------------------------------------------------- chain and n_actuated


def test_n_actuated_mismatch() -> None:
    with pytest.raises(URDFFrameError) as info:
        validate_urdf(GOOD, tip_frame="tip", n_actuated=2)
    msg = str(info.value)
    assert str(GOOD) in msg
    assert "n_actuated=2" in msg and "has 3 actuated" in msg
    assert "'joint1', 'joint2', 'joint3'" in msg and "tip_joint" not in msg


def test_n_actuated_from_base_link() -> None:
    validate_urdf(GOOD, tip_frame="tip", base_link="l1", n_actuated=2)
    validate_urdf(GOOD, tip_frame="l3", base_link="l3", n_actuated=0)
    with pytest.raises(URDFFrameError, match=r"'l1' -> 'tip' has 2 actuated.*'joint2', 'joint3'"):
        validate_urdf(GOOD, tip_frame="tip", base_link="l1", n_actuated=3)


def test_n_actuated_without_tip_counts_whole_tree() -> None:
    validate_urdf(GOOD, n_actuated=3)
    with pytest.raises(URDFFrameError, match="tree below 'base' has 3 actuated"):
        validate_urdf(GOOD, n_actuated=1)


def test_mimic_joint_is_not_actuated(tmp_path: Path) -> None:
    path = _variant(
        tmp_path,
        '<parent link="l2"/><child link="l3"/>',
        '<parent link="l2"/><child link="l3"/><mimic joint="joint2" multiplier="1"/>',
    )
    validate_urdf(path, tip_frame="tip", n_actuated=2)


def test_tip_not_below_base_link() -> None:
    with pytest.raises(URDFFrameError, match=r"not below base_link 'l3'.*l1 <- base"):
        validate_urdf(GOOD, tip_frame="l1", base_link="l3")


def test_unknown_base_link() -> None:
    with pytest.raises(URDFFrameError, match=r"no link named 'l4'.*'l1'"):
        validate_urdf(GOOD, tip_frame="tip", base_link="l4")


@pytest.mark.parametrize(
    "kwargs",
    [{"n_actuated": -1}, {"n_actuated": True}, {"n_actuated": 3.0}, {"tip_frame": ""}],
)
def test_bad_arguments(kwargs: dict) -> None:
    with pytest.raises(ParameterError):
        validate_urdf(GOOD, **kwargs)


# -------------------------------------------------------------- more defects, made on the fly

VARIANTS = [
    # (old, new, exception class, phrase)
    ('<robot name="chain">', "<robot>", URDFStructureError, "non-empty 'name'"),
    ('<link name="l3">', '<link name="l2">', URDFStructureError, "link names must be unique"),
    ('<joint name="joint3"', '<joint name="joint2"', URDFStructureError, "must be unique"),
    ('name="joint2" type="revolute"', 'name="joint2" type="hinge"', URDFJointError, "type must"),
    ('<child link="l1"/>', '<child link="l1"/><child link="l2"/>', URDFStructureError, "exactly"),
    ('<parent link="l3"/><child link="tip"/>', '<parent link="tip"/><child link="tip"/>',
     URDFStructureError, "'tip_joint' form a cycle"),
    ('<parent link="l3"/><child link="tip"/>', '<parent link="base"/><child link="l3"/>',
     URDFStructureError, "at most one joint"),
    ('<link name="tip">', '<link name="tip"/><link name="extra">', URDFStructureError,
     "2 roots: 'base', 'extra'"),
    ('<mass value="0.1"/>', "", URDFInertialError, "mass must be a finite number > 0 kg"),
    ('<mass value="0.1"/>', '<mass value="1_0"/>', URDFInertialError, "not a number"),
    ('<mass value="0.1"/>', '<mass value="1e999"/>', URDFInertialError, "overflows"),
    (' ixy="0" ixz="0" iyz="0"', "", URDFInertialError, "inertia ixy must be a finite"),
    ('<origin xyz="0 0 0.05"/><mass', '<origin xyz="0 0 0.05" rpy="0 inf 0"/><mass',
     URDFInertialError, "origin rpy must be 3 finite numbers (rad)"),
    ('<origin xyz="0 0 0.1"/><axis', '<origin xyz="0 0.1"/><axis', URDFJointError,
     "origin xyz must be 3 finite numbers (m)"),
    ('<axis xyz="0 1 0"/>', '<axis xyz="0 nan 0"/>', URDFJointError, "axis must be a unit vector"),
    ('<limit lower="-3.14" upper="3.14" effort="10" velocity="5"/>', "", URDFJointError,
     "must have <limit"),
    ('effort="10" velocity="5"', 'effort="10"', URDFJointError, "'velocity' is missing"),
    ('effort="10" velocity="5"', 'effort="10" velocity="-5"', URDFJointError,
     "velocity must be a finite number >= 0 rad/s"),
    ('upper="3.14"', 'upper="inf"', URDFJointError, "limit upper must be a finite number (rad)"),
    ('<axis xyz="0 0 1"/>', '<axis xyz="0 0 1"/><dynamics damping="-1"/>', URDFJointError,
     "damping must be a finite number >= 0"),
    ('<axis xyz="0 0 1"/>', '<axis xyz="0 0 1"/><mimic joint="joint9"/>', URDFJointError,
     "mimic joint must name another joint"),
    ('<box size="0.02 0.02 0.1"/>', '<box size="0.02 0.1"/>', URDFGeometryError,
     "box size must be 3 finite numbers >= 0 m"),
    ('<box size="0.02 0.02 0.1"/>', '<capsule radius="1" length="1"/>', URDFGeometryError,
     "exactly one of box, cylinder, sphere, mesh"),
    ('<cylinder radius="0.01" length="0.1"/>', '<cylinder radius="0.01"/>', URDFGeometryError,
     "'length' is missing"),
    ('<sphere radius="0.02"/>', '<mesh filename="x.stl" scale="1 1"/>', URDFGeometryError,
     "mesh scale must be 3 finite numbers"),
    ('<sphere radius="0.02"/></geometry>',
     '<sphere radius="0.02"/></geometry><material name="m"><color rgba="1 0 0 2"/></material>',
     URDFGeometryError, "rgba must be 4 finite numbers in [0, 1]"),
    ("</robot>", '<transmission name="t"><joint name="joint1"/><actuator name="a">'
     "<mechanicalReduction>1</mechanicalReduction></actuator></transmission>"
     '<gazebo reference="l1"><foo value="nan"/></gazebo></robot>',
     URDFNumericError, "gazebo 'l1'"),
]  # fmt: skip


@pytest.mark.parametrize(("old", "new", "cls", "phrase"), VARIANTS)
def test_variant_is_rejected(
    tmp_path: Path, old: str, new: str, cls: type[URDFError], phrase: str
) -> None:
    path = _variant(tmp_path, old, new)
    with pytest.raises(cls) as info:
        validate_urdf(path)
    assert type(info.value) is cls
    assert str(path) in str(info.value)
    assert phrase in str(info.value), str(info.value)


def test_absent_axis_defaults_to_x(tmp_path: Path) -> None:
    validate_urdf(_variant(tmp_path, '<axis xyz="0 1 0"/>', ""))


def test_axis_within_tolerance(tmp_path: Path) -> None:
    validate_urdf(_variant(tmp_path, '<axis xyz="0 1 0"/>', '<axis xyz="0 1.0000005 0"/>'))


def test_fixed_joint_axis_need_not_be_unit(tmp_path: Path) -> None:
    path = _variant(tmp_path, '<child link="tip"/>', '<child link="tip"/><axis xyz="0 0 0"/>')
    validate_urdf(path)


def test_missing_file_and_directory(tmp_path: Path) -> None:
    with pytest.raises(URDFSyntaxError, match="does not exist"):
        validate_urdf(tmp_path / "nope.urdf")
    with pytest.raises(URDFSyntaxError, match="is not a file"):
        validate_urdf(tmp_path)


def test_root_must_be_robot(tmp_path: Path) -> None:
    path = tmp_path / "model.sdf"
    path.write_text('<sdf version="1.9"><model name="m"/></sdf>')
    with pytest.raises(URDFSyntaxError, match="root element must be <robot>, got <sdf>"):
        validate_urdf(path)


def test_empty_file(tmp_path: Path) -> None:
    path = tmp_path / "empty.urdf"
    path.write_text("")
    with pytest.raises(URDFSyntaxError, match="line 1"):
        validate_urdf(path)


def test_yourdfpy_failure_becomes_syntax_error(monkeypatch: pytest.MonkeyPatch) -> None:
    yourdfpy = pytest.importorskip("yourdfpy")

    def boom(*args: object, **kwargs: object) -> None:
        raise KeyError("name")

    monkeypatch.setattr(yourdfpy.URDF, "load", boom)
    with pytest.raises(URDFSyntaxError, match=r"good\.urdf: yourdfpy cannot parse.*KeyError"):
        validate_urdf(GOOD)


def test_exception_hierarchy() -> None:
    classes = [
        URDFSyntaxError,
        URDFStructureError,
        URDFInertialError,
        URDFJointError,
        URDFGeometryError,
        URDFNumericError,
        URDFFrameError,
    ]
    for cls in classes:
        assert issubclass(cls, URDFError) and issubclass(cls, ModelError)
        assert issubclass(cls, SoftslipError)
        assert cls.__name__ in validation.__all__
    assert "validate_urdf" in validation.__all__
