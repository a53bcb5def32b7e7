"""The kinds of settings file tol reads, each by the table that tells it apart (an
experiment has none of them): light, so that ``tol config --help`` lists them without
loading what reads them (:mod:`tol.lab.settings_files`)."""

KIND_TABLES: dict[str, str | None] = {"experiment": None, "comparison": "compare",
                                      "study": "study"}
