"""Reading MF-Tyre property files (runtime/files/tir.py): the example file,
malformed files (one line naming file, section and key), the parameter-file
hook ([tyre] model, tir), the reader's keys against the generated model's, and
the fuzzing of the reader."""
from pathlib import Path

import pytest
from dualsteer.runtime.files import load_parameters
from dualsteer.runtime.files.params import ParameterError
from dualsteer.runtime.files.tir import REQUIRED, TirError, load_tir
from dualsteer.runtime.model import Model
from fuzzing import fuzz_loader

EXAMPLE = Path(__file__).parent / "data" / "mf61_example.tir"


def test_the_example_file_is_read_with_its_units_and_sections():
    tir = load_tir(EXAMPLE)
    assert tir.values["PKY1"] == -15.324 and tir.values["FNOMIN"] == 4000.0
    assert tir.values["QSX1"] == -0.007764            # an optional section, read
    p = tir.parameters()
    assert p["tyre.radius"] == 0.3135 and p["tyre.vertical_stiffness"] == 209650.0
    assert p["mf61.LFZO"] == 1.05 and "mf61.UNLOADED_RADIUS" not in p and "mf61.QSX1" not in p


def _changed(tmp_path, old, new, count=1):
    text = EXAMPLE.read_text()
    assert old in text, old
    path = tmp_path / "bad.tir"
    path.write_text(text.replace(old, new, count))
    return path


@pytest.mark.parametrize("old, new, words", [
    ("PKY1  ", "PKYY1 ", ["'LATERAL_COEFFICIENTS.PKYY1'", "unknown", "PKY1"]),          # unknown key
    ("PDY2                     = -0.06452", "", ["'LATERAL_COEFFICIENTS.PDY2'", "required"]),   # missing key
    ("FITTYP                   = 61", "FITTYP = 52", ["'MODEL.FITTYP'", "FITTYP = 61", "52", "MF 5.2"]),
    ("PCX1                     = 1.579", "PCX1 = 1.5x79", ["'LONGITUDINAL_COEFFICIENTS.PCX1'", "finite number",
                                                           "'1.5x79'"]),            # non-numeric value
    ("ANGLE                    = 'radians'", "ANGLE = 'degrees'", ["'UNITS.ANGLE'", "radians", "'degrees'"]),
    ("LENGTH                   = 'meter'", "LENGTH = 'furlong'", ["'UNITS.LENGTH'", "unknown unit", "'furlong'",
                                                                 "meter", "mm", "inch", "foot"]),
    ("[VERTICAL]", "[VERTIKAL]", ["line ", "[VERTIKAL]", "not a section"]),
    ("PDX1                     = 1.0422", "PCX1 = 1.0422", ["'LONGITUDINAL_COEFFICIENTS.PCX1'", "twice"]),
    ("PCX1                     = 1.579", "PCX1 = nan", ["PCX1", "finite number", "'nan'"]),
    ("[MODEL]\n", "[MODEL]\nthis is no key\n", ["line ", "KEY = VALUE"]),
])
def test_a_malformed_file_gets_one_line_naming_section_and_key(tmp_path, old, new, words):
    path = _changed(tmp_path, old, new)
    with pytest.raises(TirError) as err:
        load_tir(path)
    message = str(err.value)
    assert "\n" not in message and message.startswith(str(path)), message
    for w in words:
        assert w in message, (w, message)


SI = {"LENGTH": 1.0, "FORCE": 1.0, "MASS": 1.0, "TIME": 1.0}
# the dimensional keys of the example file, by hand: exponents of length, force, time
EXAMPLE_DIMENSIONS = {"UNLOADED_RADIUS": (1, 0, 0), "WIDTH": (1, 0, 0), "RIM_RADIUS": (1, 0, 0),
                      "RIM_WIDTH": (1, 0, 0), "INFLPRES": (-2, 1, 0), "NOMPRES": (-2, 1, 0), "FNOMIN": (0, 1, 0),
                      "VERTICAL_STIFFNESS": (-1, 1, 0), "VERTICAL_DAMPING": (-1, 1, 1), "LONGVL": (1, 0, -1),
                      "VXLOW": (1, 0, -1)}


def _in_units(tmp_path, names, length, force, time=1.0):
    """The example file written in other units: [UNITS] ``names``, each dimensional value
    divided by its SI value of one unit (``length`` [m], ``force`` [N], ``time`` [s])."""
    lines = []
    for line in EXAMPLE.read_text().splitlines():
        key, _, rest = line.partition("=")
        key = key.strip()
        if key in names:
            line = f"{key} = '{names[key]}'"
        elif key in EXAMPLE_DIMENSIONS:
            a, b, c = EXAMPLE_DIMENSIONS[key]
            value = float(rest.split("$")[0]) / (length ** a * force ** b * time ** c)
            line = f"{key} = {value!r}"
        lines.append(line)
    path = tmp_path / "converted.tir"
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("names, length, force, time", [
    ({"LENGTH": "mm", "FORCE": "kN"}, 1e-3, 1e3, 1.0),
    ({"LENGTH": "millimeter", "FORCE": "kilonewton", "TIME": "millisecond"}, 1e-3, 1e3, 1e-3),
    ({"LENGTH": "inch", "FORCE": "pound_force", "MASS": "pound_mass"}, 0.0254, 4.4482216152605, 1.0),
    ({"LENGTH": "foot", "FORCE": "lbf", "MASS": "slug", "TIME": "sec"}, 0.3048, 4.4482216152605, 1.0),
    ({"LENGTH": "Meter", "FORCE": "Newton", "ANGLE": "radian"}, 1.0, 1.0, 1.0),     # spellings of published files
])
def test_a_file_in_other_units_gives_the_si_parameters(tmp_path, names, length, force, time):
    si = load_tir(EXAMPLE)
    converted = load_tir(_in_units(tmp_path, names, length, force, time))
    assert converted.values.keys() == si.values.keys()
    assert converted.parameters().keys() == si.parameters().keys()
    for key, value in {**si.values, **si.parameters()}.items():
        got = converted.parameters().get(key, converted.values.get(key))
        assert got == pytest.approx(value, rel=1e-12, abs=0), key
    assert si.values["LONGVL"] == 16.7 and si.values["VXLOW"] == 1.0       # [MODEL] speeds kept [m/s]
    if length != 1.0:
        raw = _in_units(tmp_path, names, length, force, time).read_text()
        assert f"UNLOADED_RADIUS = {0.3135 / length!r}" in raw            # the file really is in other units


def test_a_key_of_unestablished_unit_is_refused_in_a_file_that_is_not_si(tmp_path):
    text = EXAMPLE.read_text().replace("FNOMIN ", "Q_CAM1 = 0.5\nFNOMIN ")
    (tmp_path / "si.tir").write_text(text)
    assert load_tir(tmp_path / "si.tir").values["Q_CAM1"] == 0.5
    (tmp_path / "kn.tir").write_text(text.replace("FORCE                    = 'newton'", "FORCE = 'kN'"))
    with pytest.raises(TirError) as err:
        load_tir(tmp_path / "kn.tir")
    message = str(err.value)
    assert "\n" not in message and message.startswith(str(tmp_path / "kn.tir"))
    assert "'VERTICAL.Q_CAM1'" in message and "not established" in message and "FORCE = 'kN'" in message


def test_every_dimensional_key_is_a_key_the_reader_keeps():
    from dualsteer.runtime.files.tir import OPTIONAL, SPEEDS
    from dualsteer.runtime.files.tir_units import DIMENSIONS, UNESTABLISHED
    kept = {k for table in (REQUIRED, OPTIONAL) for keys in table.values() for k in keys} | set(SPEEDS)
    assert set(DIMENSIONS) | set(UNESTABLISHED) <= kept
    assert set(EXAMPLE_DIMENSIONS) <= set(DIMENSIONS)


def test_comments_quotes_and_case_are_read(tmp_path):
    path = _changed(tmp_path, "PCX1                     = 1.579             $Shape factor Cfx for longitudinal force",
                    "  pcx1 = 1.25 ! a comment $ another")
    assert load_tir(path).values["PCX1"] == 1.25
    assert load_tir(_changed(tmp_path, "TYRESIDE                 = 'LEFT'", "TYRESIDE = 'LEFT $ not a comment'")
                    ).values["PCX1"] == 1.579


def _variant(tmp_path, tir_name="vega85.tir", model_line='model = "mf61"', name="variant.toml"):
    path = tmp_path / name
    path.write_text(f'extends = "vega85.toml"\n[tyre]\n{model_line}\ntir = "{tir_name}"\n')
    return path


def test_a_parameter_file_takes_its_tyre_from_a_tir_file(tmp_path):
    """``[tyre] tir`` relative to the parameter file; its values win over the base file's."""
    (tmp_path / "car.tir").write_bytes(EXAMPLE.read_bytes())
    params = load_parameters(_variant(tmp_path, "car.tir"))
    assert params.model.manifest["options"]["tyre"] == "mf61"        # chosen by [tyre] model
    assert params.get("mf61.PKY1") == -15.324 and params.get("tyre.radius") == 0.3135
    assert params.source["mf61.PKY1"] == str(tmp_path / "car.tir")
    bundled = load_parameters("vega85_mf61")
    assert bundled.model.name == "tractor_mf61" and bundled.get("tyre.radius") == 0.423


def test_a_bad_tir_or_tyre_model_is_a_parameter_error(tmp_path):
    (tmp_path / "bad.tir").write_text(EXAMPLE.read_text().replace("FITTYP                   = 61", "FITTYP = 6"))
    for path, words in ((_variant(tmp_path, "bad.tir"), ["variant.toml", "'tyre.tir'", "bad.tir", "MODEL.FITTYP",
                                                         "PAC2002"]),
                        (_variant(tmp_path, "none.tir", name="other.toml"), ["'tyre.tir'", "none.tir", "not found"])):
        with pytest.raises(ParameterError) as err:
            load_parameters(path)
        assert "\n" not in str(err.value)
        for w in words:
            assert w in str(err.value), (w, str(err.value))
    with pytest.raises(ParameterError) as err:
        load_parameters(_variant(tmp_path), "tractor")
    assert "'tyre.model'" in str(err.value) and "tractor_mf61" in str(err.value)


def test_the_reader_requires_exactly_the_coefficients_of_the_mf61_models():
    keys = {k for section in REQUIRED.values() for k in section} - {"UNLOADED_RADIUS"}
    for name in ("tractor_mf61_combined",):
        model = Model.load(name)
        assert {k.split(".", 1)[1] for k in model.parameter_keys if k.startswith("mf61.")} == keys
    pure = Model.load("tractor_mf61")
    assert {k for k in pure.parameter_keys if k.startswith("mf61.R")} == set()


def test_fuzz_tir_file():
    fuzz_loader(lambda folder: load_tir(folder / "tyre.tir"), {"tyre.tir": EXAMPLE.read_bytes()}, "tyre.tir",
                name="tir")
