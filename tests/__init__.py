"""The suite (a regular package, so that `tests.helpers` is ours: Hershey-Fonts installs a top-level `tests`)."""
