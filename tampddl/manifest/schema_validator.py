"""A JSON Schema (draft 2020-12) validator for the keywords the manifest's schema uses.

Importing jsonschema takes about 0.1 s (its format checkers and the referencing library
come with it, whatever is used), a sixth of `tampddl lint`'s start-up, for one small schema.
`SchemaValidator.iter_errors` yields the same errors as jsonschema's `Draft202012Validator`
for this subset, in the same order, with the attributes the loader reads (`validator`,
`validator_value`, `instance`, `schema`, `absolute_path`, `message`, `context`), so the M002
diagnostics do not depend on which one ran (`tests/test_manifest_schema_validator.py` compares
them). A schema using a keyword outside the subset is refused when the validator is made:
a schema edit cannot go unchecked.
"""

from __future__ import annotations

import numbers
from collections import deque
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

Schema = Any  # a mapping or a boolean, as JSON Schema's
PathPart = Any  # a key (a YAML key can be any scalar) or a list index

# Keywords without effect on validation: annotations and the places subschemas live in.
ANNOTATIONS = frozenset({"$schema", "$comment", "$defs", "title", "description",
                         "errorMessage", "then", "else"})
TYPE_NAMES = frozenset({"object", "array", "number", "integer", "string", "boolean", "null"})


class SchemaError(ValueError):
    """The schema uses something this validator does not implement."""


class ValidationError:
    """One violation, shaped as jsonschema's: `path` is relative to the parent's (an
    `anyOf`'s alternatives are in its `context`), `absolute_path` from the document's root."""

    def __init__(self, message: str, context: list[ValidationError] | None = None) -> None:
        self.message = message
        self.validator: str | None = None
        self.validator_value: Any = None
        self.instance: Any = None
        self.schema: Schema = None
        self.path: deque[PathPart] = deque()
        self.schema_path: deque[PathPart] = deque()
        self.context = context or []
        self.parent: ValidationError | None = None
        self._located = False
        for error in self.context:
            error.parent = self

    def locate(self, keyword: str, value: Any, instance: Any, schema: Schema) -> None:
        """Set where it happened, once: the innermost keyword's call sets it (as jsonschema)."""
        if not self._located:
            self.validator, self.validator_value = keyword, value
            self.instance, self.schema = instance, schema
            self._located = True

    @property
    def absolute_path(self) -> deque[PathPart]:
        if self.parent is None:
            return self.path
        return deque([*self.parent.absolute_path, *self.path])

    def __repr__(self) -> str:
        return f"<ValidationError: {self.message!r}>"


class SchemaValidator:
    """Validates instances against `schema`; refuses (SchemaError) one it cannot check."""

    def __init__(self, schema: Schema) -> None:
        self.schema = schema
        check_supported(schema, schema)

    def iter_errors(self, instance: Any) -> Iterator[ValidationError]:
        return self.descend(instance, self.schema)

    def is_valid(self, instance: Any, schema: Schema) -> bool:
        return next(self.descend(instance, schema), None) is None

    def descend(self, instance: Any, schema: Schema, path: PathPart = None,
                schema_path: PathPart = None) -> Iterator[ValidationError]:
        if schema is True:
            return
        if schema is False:
            error = ValidationError(f"False schema does not allow {instance!r}")
            error.locate(None, None, instance, schema)  # type: ignore[arg-type]
            yield placed(error, path, schema_path)
            return
        for keyword, value in schema.items():
            check = KEYWORDS.get(keyword)
            if check is None:
                continue
            for error in check(self, value, instance, schema):
                error.locate(keyword, value, instance, schema)
                if keyword not in ("if", "$ref"):
                    error.schema_path.appendleft(keyword)
                yield placed(error, path, schema_path)

    def resolve(self, reference: str) -> Schema:
        return resolve_pointer(self.schema, reference)


def placed(error: ValidationError, path: PathPart, schema_path: PathPart) -> ValidationError:
    if path is not None:
        error.path.appendleft(path)
    if schema_path is not None:
        error.schema_path.appendleft(schema_path)
    return error


def resolve_pointer(root: Schema, reference: str) -> Schema:
    """A reference within the schema ("#/$defs/name"); no other is supported."""
    if not reference.startswith("#/"):
        raise SchemaError(f"unsupported $ref {reference!r}: only '#/...' within the schema")
    target = root
    for part in reference[2:].split("/"):
        part = part.replace("~1", "/").replace("~0", "~")
        if not isinstance(target, Mapping) or part not in target:
            raise SchemaError(f"unresolvable $ref {reference!r}")
        target = target[part]
    return target


# -- types and equality, as jsonschema's for draft 2020-12 ----------------------------------


def is_type(instance: Any, name: str) -> bool:
    if name == "object":
        return isinstance(instance, dict)
    if name == "array":
        return isinstance(instance, list)
    if name == "string":
        return isinstance(instance, str)
    if name == "boolean":
        return isinstance(instance, bool)
    if name == "null":
        return instance is None
    if isinstance(instance, bool):
        return False
    if name == "integer":
        return isinstance(instance, int) or (isinstance(instance, float) and instance.is_integer())
    return isinstance(instance, numbers.Number)  # "number"


_TRUE, _FALSE = object(), object()


def unbool(value: Any) -> Any:
    """True and False apart from 1 and 0."""
    return _TRUE if value is True else _FALSE if value is False else value


def equal(one: Any, two: Any) -> bool:
    if one is two:
        return True
    if isinstance(one, str) or isinstance(two, str):
        return one == two
    if isinstance(one, Sequence) and isinstance(two, Sequence):
        return len(one) == len(two) and all(equal(a, b) for a, b in zip(one, two))
    if isinstance(one, Mapping) and isinstance(two, Mapping):
        return len(one) == len(two) and all(
            key in two and equal(value, two[key]) for key, value in one.items())
    return unbool(one) == unbool(two)


# -- keywords: each yields its errors, with jsonschema's messages ---------------------------

Errors = Iterator[ValidationError]


def check_ref(validator: SchemaValidator, reference: str, instance: Any, schema: Schema) -> Errors:
    yield from validator.descend(instance, validator.resolve(reference))


def check_type(validator: SchemaValidator, types: Any, instance: Any, schema: Schema) -> Errors:
    names = [types] if isinstance(types, str) else types
    if not any(is_type(instance, name) for name in names):
        yield ValidationError(f"{instance!r} is not of type {', '.join(map(repr, names))}")


def check_required(validator: SchemaValidator, required: list, instance: Any,
                   schema: Schema) -> Errors:
    if is_type(instance, "object"):
        for key in required:
            if key not in instance:
                yield ValidationError(f"{key!r} is a required property")


def check_properties(validator: SchemaValidator, properties: dict, instance: Any,
                     schema: Schema) -> Errors:
    if is_type(instance, "object"):
        for key, subschema in properties.items():
            if key in instance:
                yield from validator.descend(instance[key], subschema, path=key, schema_path=key)


def check_additional_properties(validator: SchemaValidator, additional: Schema, instance: Any,
                                schema: Schema) -> Errors:
    if not is_type(instance, "object"):
        return
    known = schema.get("properties", {})
    # A set, as jsonschema's: the same keys in the same order make the same iteration order.
    extras = set(key for key in instance if key not in known)
    if isinstance(additional, dict):
        for extra in extras:
            yield from validator.descend(instance[extra], additional, path=extra)
    elif not additional and extras:
        names = sorted(extras, key=str)
        verb = "was" if len(names) == 1 else "were"
        yield ValidationError("Additional properties are not allowed "
                              f"({', '.join(map(repr, names))} {verb} unexpected)")


def check_items(validator: SchemaValidator, items: Schema, instance: Any,
                schema: Schema) -> Errors:
    if is_type(instance, "array"):
        for index, item in enumerate(instance):
            yield from validator.descend(item, items, path=index)


def too_short(instance: Any, least: int) -> ValidationError:
    return ValidationError(
        f"{instance!r} {'should be non-empty' if least == 1 else 'is too short'}")


def check_min_items(validator: SchemaValidator, least: int, instance: Any,
                    schema: Schema) -> Errors:
    if is_type(instance, "array") and len(instance) < least:
        yield too_short(instance, least)


def check_max_items(validator: SchemaValidator, most: int, instance: Any,
                    schema: Schema) -> Errors:
    if is_type(instance, "array") and len(instance) > most:
        yield ValidationError(
            f"{instance!r} {'is expected to be empty' if most == 0 else 'is too long'}")


def check_min_length(validator: SchemaValidator, least: int, instance: Any,
                     schema: Schema) -> Errors:
    if is_type(instance, "string") and len(instance) < least:
        yield too_short(instance, least)


def check_exclusive_minimum(validator: SchemaValidator, minimum: Any, instance: Any,
                            schema: Schema) -> Errors:
    if is_type(instance, "number") and instance <= minimum:
        yield ValidationError(
            f"{instance!r} is less than or equal to the minimum of {minimum!r}")


def check_enum(validator: SchemaValidator, values: list, instance: Any,
               schema: Schema) -> Errors:
    if all(not equal(value, instance) for value in values):
        yield ValidationError(f"{instance!r} is not one of {values!r}")


def check_const(validator: SchemaValidator, value: Any, instance: Any, schema: Schema) -> Errors:
    if not equal(instance, value):
        yield ValidationError(f"{value!r} was expected")


def check_not(validator: SchemaValidator, negated: Schema, instance: Any,
              schema: Schema) -> Errors:
    if validator.is_valid(instance, negated):
        yield ValidationError(f"{instance!r} should not be valid under {negated!r}")


def check_any_of(validator: SchemaValidator, alternatives: list, instance: Any,
                 schema: Schema) -> Errors:
    failures: list[ValidationError] = []
    for index, alternative in enumerate(alternatives):
        errors = list(validator.descend(instance, alternative, schema_path=index))
        if not errors:
            return
        failures.extend(errors)
    yield ValidationError(f"{instance!r} is not valid under any of the given schemas",
                          context=failures)


def check_if(validator: SchemaValidator, condition: Schema, instance: Any,
             schema: Schema) -> Errors:
    branch = "then" if validator.is_valid(instance, condition) else "else"
    if branch in schema:
        yield from validator.descend(instance, schema[branch], schema_path=branch)


KEYWORDS = {
    "$ref": check_ref,
    "type": check_type,
    "required": check_required,
    "properties": check_properties,
    "additionalProperties": check_additional_properties,
    "items": check_items,
    "minItems": check_min_items,
    "maxItems": check_max_items,
    "minLength": check_min_length,
    "exclusiveMinimum": check_exclusive_minimum,
    "enum": check_enum,
    "const": check_const,
    "not": check_not,
    "anyOf": check_any_of,
    "if": check_if,
}


# -- what the validator accepts as a schema -------------------------------------------------


def check_supported(schema: Schema, root: Schema, where: str = "#") -> None:
    """Refuse a keyword outside `KEYWORDS` and `ANNOTATIONS`, or a form of one it does not
    implement, anywhere in `schema` (subschemas and `$defs` included)."""
    if isinstance(schema, bool):
        return
    if not isinstance(schema, dict):
        raise SchemaError(f"{where}: a schema is a mapping or a boolean")
    for keyword, value in schema.items():
        if keyword not in KEYWORDS and keyword not in ANNOTATIONS:
            raise SchemaError(f"{where}: keyword {keyword!r} is not supported")
        for place, subschema in subschemas(keyword, value, where):
            check_supported(subschema, root, place)
    if "$ref" in schema:
        resolve_pointer(root, schema["$ref"])
    if "type" in schema:
        names = [schema["type"]] if isinstance(schema["type"], str) else schema["type"]
        if not set(names) <= TYPE_NAMES:
            raise SchemaError(f"{where}: unknown type in {schema['type']!r}")


def subschemas(keyword: str, value: Any, where: str) -> list[tuple[str, Schema]]:
    """The schemas inside `value` of `keyword`; SchemaError for a form not implemented."""
    here = f"{where}/{keyword}"
    if keyword in ("properties", "$defs"):
        return [(f"{here}/{name}", schema) for name, schema in value.items()]
    if keyword == "anyOf":
        if not isinstance(value, list) or not value:
            raise SchemaError(f"{here}: expected a non-empty list of schemas")
        return [(f"{here}/{index}", schema) for index, schema in enumerate(value)]
    if keyword == "items" and not isinstance(value, dict):
        raise SchemaError(f"{here}: only a schema (a mapping) is supported")
    if keyword in ("additionalProperties", "items", "not", "if", "then", "else"):
        return [(here, value)]
    return []
