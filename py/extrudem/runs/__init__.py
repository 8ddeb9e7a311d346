"""Running the model on a dataset: the runs a dataset needs (study), run many at once on the local cores or a
Dask cluster (campaign), and the ``extrudem compare`` pipeline from the data to the report (pipeline)."""
