"""Measurements and what is made of them beside the model's predictions: the data format and its observables,
the comparison, the continuum estimates, the report and the ledger. Never imports yade; takes predictions."""
