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
