"""The paper's interlayer law, parameter sets and variants as a contactlaws plugin."""
from .law import MGS2024Law, MGS2024Parameters
from .variants import CurvatureCorrected, StrainAdjusted

__all__ = ["MGS2024Law", "MGS2024Parameters", "CurvatureCorrected", "StrainAdjusted"]
