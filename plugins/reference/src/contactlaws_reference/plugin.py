"""Entry point: the calibrated parameter sets (``parameter_sets/*.toml``), the measured shell constants as sets
of the ``graphene`` material (``data/shell_constants.json``) and the recommendations per atomistic potential."""
import json
from importlib import resources

from contactlaws import MaterialSpec, Recommendation, hookimpl, package_parameter_sets
from contactlaws.nanotube import ROLLING_KEYS

#: what each calibration was measured against (docs/validation.md)
ACCURACY = {
    "LJ-AIREBO": "calibrated on flat LJ-in-AIREBO scans, rigid LJ-in-AIREBO tubes and AIREBO shell constants; "
                 "against flexible LAMMPS statics of 8 pairs (docs/validation.md): gaps within 0.0004 nm, zigzag "
                 "pull-out within 0.5 % (fe-both), armchair 14-35 % high (+10 to +16 % with fe.interaction = 'atoms'); "
                 "with fe.walls = 'lattice' too and the walls held at their symmetric orientation, where the "
                 "statics' walls settle (loading.relative_rotation = 'symmetric'), every zigzag and armchair pair "
                 "within 3 % (-2.0 to +2.4 %) in 22-99 s; the atomistic fidelity's Newton statics in the shortest "
                 "periodic box take 7-33 s per armchair pair (docs/performance.md)",
    "KC-REBO": "calibrated on flat KC scans, rigid KC tubes (walls at REBO's own bond, 0.14203 nm) and REBO shell "
               "constants at that lattice; against flexible LAMMPS statics of 8 pairs (docs/validation.md): gaps "
               "within 0.0011 nm, zigzag pull-out within 2 % (cheap rung) and 1.7-6.9 % high (fe-both), armchair "
               "40-74 % low (-26 to -3 % with fe.interaction = 'atoms'); with fe.interaction = 'atoms', "
               "fe.walls = 'lattice' (each wall's stiffness its lattice's, LAMMPS) and the walls at their symmetric "
               "orientation (loading.relative_rotation = 'symmetric') every zigzag and armchair pair within 3 % "
               "(-1.9 to +1.6 %) and gaps within 0.0001 nm, at 0.2-3.4 times the CG statics' cost",
}


@hookimpl
def contactlaws_parameter_sets():
    return package_parameter_sets("contactlaws_reference")


@hookimpl
def contactlaws_materials():
    text = resources.files("contactlaws_reference").joinpath("data", "shell_constants.json").read_text()
    consts = json.loads(text)
    return [MaterialSpec("graphene", "shellfe.materials:SheetMaterial",
                         {intra.upper(): c["values"] for intra, c in consts.items()},
                         "graphene shell constants measured with LAMMPS (cntatomistic.materials)",
                         geometry_keys=ROLLING_KEYS)]


@hookimpl
def contactlaws_recommendations():
    return [Recommendation("LJ-AIREBO", "multishell", "LJ-AIREBO-K3C", "graphene", "AIREBO", ("curvature",),
                           source="flat_LJ-AIREBO.nc (full registry cell), rigid_tubes_LJ-AIREBO.json (curved "
                                  "bilayers) and AIREBO sheets and tubes",
                           accuracy=ACCURACY["LJ-AIREBO"]),
            Recommendation("KC-REBO", "multishell", "KC-REBO-K5C", "graphene", "REBO", ("curvature",),
                           source="flat_KC-REBO.nc (full registry cell), rigid_tubes_KC-REBO.json (curved bilayers) "
                                  "and REBO sheets and tubes, all at REBO's bond 0.14203 nm",
                           accuracy=ACCURACY["KC-REBO"])]
