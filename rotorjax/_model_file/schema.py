"""The model file's schema: its format name and version, the suffixes, and the fields of each
table (name: (kind, required)); `rotorjax._model_file` describes the format."""

from .._elements.bearing import COEFFICIENT_NAMES as _COEFFICIENTS
from .._elements.journal_bearing import JournalBearing
from .._elements.nonlinear import CubicSpring
from .._elements.nonlinear_laws import RubContact, SqueezeFilmDamper
from .._elements.seal import BlackChildsSeal, MuszynskaSeal

FORMAT = "rotorjax-model"
SCHEMA_VERSION = 1
SUFFIXES = (".toml", ".json")

_NUM, _COEF, _LIST = "a number", "a number or a list of numbers", "a list of numbers"
_INT, _BOOL, _STR = "an integer", "true or false", "a string"
_SECTIONS = ("materials", "shaft", "disk", "bearing", "seal", "nonlinear")
_TAG = dict(tag=(_STR, False))

_MATERIAL = dict(name=(_STR, True), id=(_STR, False), rho=(_NUM, True), E=(_NUM, False),
                 G_s=(_NUM, False), Poisson=(_NUM, False))
_SHAFT = dict(n=(_INT, False), L=(_NUM, True), idl=(_NUM, True), odl=(_NUM, True), material=(_STR, True),
              idr=(_NUM, False), odr=(_NUM, False), eta_v=(_NUM, False), eta_h=(_NUM, False),
              alpha=(_NUM, False), beta=(_NUM, False),
              shear_effects=(_BOOL, False), rotary_inertia=(_BOOL, False), gyroscopic=(_BOOL, False),
              shear_method_calc=(_STR, False), **_TAG)
_DISK = dict(n=(_INT, True), m=(_NUM, True), Id=(_NUM, True), Ip=(_NUM, True), alpha=(_NUM, False), **_TAG)
_BEARING = dict(n=(_INT, True), **{k: (_COEF, k in ("kxx", "cxx")) for k in _COEFFICIENTS},
                frequency=(_LIST, False), extrapolation=(_STR, False), **_TAG)
_MUSZYNSKA = dict(kind=(_STR, True), n=(_INT, True),
                  **{k: (_NUM, True) for k in ("K0", "D0", "mf", "tau0", "b", "n_exp", "clearance")}, **_TAG)
_BLACK_CHILDS = dict(kind=(_STR, True), n=(_INT, True),
                     **{k: (_NUM, True) for k in ("L", "R", "c", "dP", "rho", "nu")},
                     **{k: (_NUM, False) for k in ("z", "n0", "m0", "tau0", "b", "n_exp", "Re_a", "V")}, **_TAG)
_SEAL_KINDS = {"muszynska": (MuszynskaSeal, _MUSZYNSKA), "black_childs": (BlackChildsSeal, _BLACK_CHILDS)}
_KIND = dict(kind=(_STR, True), n=(_INT, True))
_CUBIC_SPRING = dict(**_KIND, k3=(_NUM, True), k1=(_NUM, False), **_TAG)
_RUB = dict(**_KIND, clearance=(_NUM, True), k_contact=(_NUM, True),
            **{k: (_NUM, False) for k in ("mu", "radius", "smoothing", "slip_velocity")}, **_TAG)
_SQUEEZE_FILM_DAMPER = dict(**_KIND, **{k: (_NUM, True) for k in ("R", "L", "c", "mu")},
                            cavitation=(_STR, False), **_TAG)
_JOURNAL_BEARING = dict(**_KIND, **{k: (_NUM, True) for k in ("D", "L", "c", "mu")}, load=(_COEF, False),
                        apply_load=(_BOOL, False), **_TAG)
_NONLINEAR_KINDS = {"cubic_spring": (CubicSpring, _CUBIC_SPRING), "rub": (RubContact, _RUB),
                    "squeeze_film_damper": (SqueezeFilmDamper, _SQUEEZE_FILM_DAMPER),
                    "journal_bearing": (JournalBearing, _JOURNAL_BEARING)}


def _suffix(path):
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(f"{path}: unknown model-file suffix {path.suffix!r}; "
                         f"fix: use one of {', '.join(SUFFIXES)}")
    return suffix
