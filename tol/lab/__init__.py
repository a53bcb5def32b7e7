"""The lab: comparisons, studies, analysis and benchmarks, built on the whole life cycle."""
