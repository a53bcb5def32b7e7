"""Studies: several experiment files, each repeated over seeds, compared generation by
generation (does learning, does inheriting learned brains, make evolution better?)."""
