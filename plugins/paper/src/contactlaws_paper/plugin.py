"""Entry point of the plugin: registers the law, its parameter sets and the variants."""
from contactlaws import LawSpec, VariantSpec, hookimpl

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
