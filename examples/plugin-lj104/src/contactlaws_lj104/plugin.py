"""Entry point of the plugin (``contactlaws.plugins`` group, name ``lj104``)."""
from contactlaws import LawSpec, ParameterSetSpec, hookimpl

from .law import LJ104Law, LJ104Parameters, carbon_parameters


@hookimpl
def contactlaws_laws():
    return [LawSpec(name="lj104", factory=LJ104Law, parameter_model=LJ104Parameters,
                    description=LJ104Law.description, default_parameter_set="LJ-carbon")]


@hookimpl
def contactlaws_parameter_sets():
    return [ParameterSetSpec(
        law="lj104", name="LJ-carbon", values=carbon_parameters(),
        source="carbon LJ sigma = 0.34 nm, epsilon = 2.8437 meV (Stuart et al. 2000, as in "
               "Mokhalingam et al. 2024 Eq. vdw); rho = 4/(3 sqrt(3) a_cc^2), a_cc = 0.1397 nm",
        description="graphene-graphene, rho = 39.44 /nm^2")]
