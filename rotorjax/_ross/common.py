"""What both conversions share: the ROSS import, the constructor arguments from_ross has reviewed
and the reasons it refuses a value, and the collector that raises every problem of a conversion
together (see `rotorjax._ross`)."""

import inspect

from .._elements.bearing import COEFFICIENT_NAMES as _COEFFICIENTS

ROSS_INSTALL = 'pip install "rotorjax[ross]"'
# ROSS classes whose linear model is the coefficient table computed at construction.
TABLE_BEARINGS = ("BearingElement", "SealElement", "BearingFluidFlow", "BallBearingElement",
                  "RollerBearingElement", "CylindricalBearing", "PlainJournal", "TiltingPad",
                  "SqueezeFilmDamper", "LabyrinthSeal", "HolePatternSeal", "HybridSeal")
_MASSES = ("mxx", "mxy", "myx", "myy")
_AXIAL = ("kzz", "czz", "mzz")
_MAX_LISTED = 3  # elements named per reason
_MISSING = object()
# Two table speeds closer than this (relative) are one speed: ROSS's compressor_example writes the same
# speeds with 16 and with 10 significant digits (733.0382858376183 in its bearings, 733.0382858378999 in
# 11 of its seals, 3.8e-13 apart). A linear table there is off ROSS's model by slope x 1e-9 relative at most.
SAME_SPEED_RTOL = 1e-9
_BEARING_ARGUMENTS = {"n", "speed", "frequency", "interpolation", "n_link", *_COEFFICIENTS, *_MASSES, *_AXIAL,
                      "tag", "scale_factor", "color", "radial_clearance", "seal_leakage"}
# The constructor arguments of ROSS 2.3 and 3.1 that from_ross has reviewed: each is converted, checked
# on its own (a value rotorjax cannot hold raises with its reason), or does not enter the lateral
# matrices (names, drawing, the operating-speed labels min_w/max_w/rated_w, ROSS 3's radial_clearance
# of the clearance analysis, a seal's leakage). Any other argument with a non-default value raises:
# a later ROSS may have added it to the model.
_ARGUMENTS = dict(
    Rotor={"shaft_elements", "disk_elements", "bearing_elements", "point_mass_elements", "motor_element",
           "modal_damping_ratio", "default_damping_ratio", "alpha", "beta", "min_w", "max_w", "rated_w", "tag"},
    ShaftElement={"L", "idl", "odl", "idr", "odr", "material", "n", "axial_force", "torque", "shear_effects",
                  "rotary_inertia", "gyroscopic", "shear_method_calc", "alpha", "beta", "tag"},
    DiskElement={"n", "m", "Id", "Ip", "tag", "scale_factor", "color"},
    PointMass={"n", "m", "mx", "my", "mz", "tag", "scale_factor", "color"},
    BearingElement=_BEARING_ARGUMENTS,
    SealElement=_BEARING_ARGUMENTS,
)
_WHY = dict(
    coaxial="a rotor of several coaxial shafts; rotorjax models one shaft",
    gears="shafts coupled by gears; rotorjax models one shaft and has no gear element",
    subclass="a ROSS Rotor subclass not reviewed for conversion",
    layer_length="is a parallel layer of another length; rotorjax needs the layers at one position to have "
                 "the same L",
    gap="a gap, a second shaft or elements out of order (rotorjax: one shaft, its positions in order)",
    shaft_class="no rotorjax equivalent (rotorjax has ShaftElement only)",
    prestress="(geometric stiffness) are not modelled in rotorjax",
    hutchinson="shear_method_calc='hutchinson' in ROSS 2.3 lacks a factor (1 + Poisson); rotorjax's "
               "'hutchinson' is the corrected coefficient, a different model (use 'cowper')",
    off_shaft="is not a shaft node; support-system nodes (n_link) are not modelled in rotorjax",
    disk_class="no rotorjax equivalent (rotorjax has rigid DiskElement only)",
    mass_class="no rotorjax equivalent",
    anisotropic="mx != my; a rotorjax disk has one mass",
    n_link="links it to another node; rotorjax supports act between a shaft node and the ground "
           "(support systems are not modelled)",
    bearing_mass="are non-zero; rotorjax bearings have no mass",
    axial_only="axial-only support (kzz, czz); rotorjax has no axial DOF",
    magnetic="an active magnetic bearing (actuator and controller): its coefficients are the controller's "
             "frequency response, and rotorjax has no active-bearing element",
    thrust="an axial (thrust) bearing; rotorjax has no axial DOF",
    bearing_class="a bearing class without a reviewed rotorjax equivalent",
    overrides="overrides BearingElement.K/C/M, so its model is not its table",
    not_finite="its coefficients are not finite at bearing_speeds (an element exported by to_ross with "
               "extrapolation='raise' is NaN outside its table)",
    duplicate_tag="ROSS needs unique tags",
    internal_damping="(internal damping) has no ROSS equivalent",
    rj_hutchinson="shear_method_calc='hutchinson' is the corrected Hutchinson coefficient; ROSS 2.3's "
                  "'hutchinson' differs by a factor (1 + Poisson)",
    seal="a nonlinear seal force has no ROSS equivalent; pass seal_speeds=[...] to export its "
         "linearisation as a ross.SealElement",
    whirl="is a table in the whirl (excitation) frequency (ROSS 3); rotorjax tabulates supports in the rotor "
          "speed only: tabulate the coefficients in speed=[...] for a synchronous model",
    modal_damping="(modal damping, ROSS's C built from the undamped modes) has no rotorjax equivalent; give "
                  "the damping as elements (bearings, Rayleigh alpha/beta) instead",
    motor="an electric motor (ROSS 3 MotorElement) has no rotorjax equivalent; build the ROSS rotor without it "
          "(a DiskElement can carry its inertia)",
    unreviewed="is a constructor argument that from_ross has not reviewed (ROSS {version}) and it is not at "
               "its default: it may change the lateral model, so it is not dropped silently",
    disk_damping="(mass-proportional disk damping) needs ROSS 3's Rotor(alpha=, beta=), which holds it only as "
                 "one rotor-wide alpha, beta: every shaft element with that alpha and beta and every disk with "
                 "that alpha",
    nonlinear="a nonlinear nodal force has no ROSS equivalent (ROSS has no nonlinear elements); remove "
              "it for the export (its linearisation, element.matrices(speed): at the centre, or at a "
              "loaded JournalBearing's equilibrium, is what a ross.BearingElement can hold)",
)


def _import_ross():
    try:
        import ross
    except ImportError as err:
        raise ImportError("rotorjax.from_ross / to_ross need ROSS (ross-rotordynamics 2.3 below Python "
                          f"3.13, 3.x from 3.13): {ROSS_INSTALL}") from err
    return ross


class _Problems:
    """The problems found in one conversion, raised together; elements with
    the same reason are listed on one line."""

    def __init__(self, what):
        self.what, self.groups = what, {}

    def add(self, kind, subject, reason):
        self.groups.setdefault((kind, reason), []).append(subject)

    @property
    def count(self):
        return sum(len(v) for v in self.groups.values())

    def raise_if_any(self):
        if not self.groups:
            return
        lines = []
        for (_, reason), subjects in self.groups.items():
            more = f" and {len(subjects) - _MAX_LISTED} more" if len(subjects) > _MAX_LISTED else ""
            lines.append(f"  - {'; '.join(subjects[:_MAX_LISTED])}{more}: {reason}")
        kind = next(iter(self.groups))[0]
        raise kind(f"{self.what} ({self.count} problem(s)):\n" + "\n".join(lines))


def _name(el, field, i):
    return f"{type(el).__name__} {field}[{i}] (tag {getattr(el, 'tag', None)!r}, n={getattr(el, 'n', None)})"


def _speed_axis_name(rs):
    """The attribute holding a bearing's rotor-speed table: ROSS 3's ``speed``
    (its ``frequency`` is the whirl frequency); ROSS 2.3's ``frequency``."""
    return "speed" if "speed" in inspect.signature(rs.BearingElement.__init__).parameters else "frequency"
