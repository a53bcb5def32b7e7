"""The paper's comparison: BEA against BO and the EA on several robots and seeds."""
