"""Input checks that name the parameter, its value and the allowed range, before anything runs."""


class ParameterError(ValueError):
    """A parameter outside its allowed range."""


def require(name, value, ok, allowed):
    """Raise ParameterError("<name>=<value>: must be <allowed>") unless ``ok``."""
    if not ok:
        shown = f"{value:.6g}" if isinstance(value, (int, float)) and not isinstance(value, bool) else repr(value)
        raise ParameterError(f"{name}={shown}: must be {allowed}")
    return value
