"""The base of every section of the case schema (:mod:`sloshsph.config`), in the bottom layer so
that a module that owns options of its own — a wall treatment's constants — can declare them
beside its code: unknown keys are errors, types are strict, defaults are validated, and a
resolved case is immutable."""

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

Auto = Literal["auto"]
Positive = Annotated[float, Field(gt=0)]


class Section(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, validate_default=True, frozen=True)

    def __dir__(self):
        """The table's keys and sloshsph's own methods (``replace``, ``save``, ``derived`` on a
        case), not pydantic's forty: what ``dir(case)`` and tab completion should show.  The
        pydantic ones still work (``case.model_dump()``)."""
        own = {name for klass in type(self).__mro__ if klass.__module__.startswith("sloshsph")
               for name in vars(klass) if not name.startswith(("_", "model_"))}
        return sorted(set(type(self).model_fields) | own | {"model_dump"})
