"""Entry point of the plugin: registers the law, its parameter sets and the variants."""
from contactlaws import LawSpec, MaterialSpec, VariantSpec, hookimpl

from .law import MGS2024Law, MGS2024Parameters
from .parameter_sets import parameter_sets
from .variants import CurvatureCorrected, StrainAdjusted


@hookimpl
def contactlaws_laws():
    return [LawSpec(name="mgs2024", factory=MGS2024Law, parameter_model=MGS2024Parameters,
                    description=MGS2024Law.description, default_parameter_set="LJ")]


@hookimpl
def contactlaws_parameter_sets():
    return parameter_sets()


@hookimpl
def contactlaws_variants():
    return [VariantSpec("curvature", CurvatureCorrected, CurvatureCorrected.description),
            VariantSpec("strain", StrainAdjusted, StrainAdjusted.description)]


@hookimpl
def contactlaws_materials():
    # the shell constants of graphene, paper Appendix B, Table coil_param (REBO+LJ and DFT rows): Lame
    # constants [N/m], bending stiffness [nN nm]; the model is the shell engine's generic sheet
    return [MaterialSpec("graphene", "shellfe.materials:SheetMaterial", {
        "REBO+LJ": {"lam": 48.27, "mu": 131.42, "c_b": 0.354},
        "DFT": {"lam": 69.01, "mu": 143.05, "c_b": 0.242},
    }, "graphene membrane + bending, paper Appendix B Table coil_param")]
