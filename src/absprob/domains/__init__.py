"""Domain classes built on the relational core: each turns a problem and a goal into a ground
model. Every class, shipped or a user's, is found through the registry
(:mod:`absprob.domains.registry`; docs/domains.md)."""

from __future__ import annotations

from ..relational import DomainClass
from .base import GroundModel
from .registry import (
    DomainRecord, check_registers, domain_record, domain_source, import_configured_module, import_module_of,
    module_digest, register_domain, registered_domains, require_domain, trusted_modules,
)

__all__ = ["DomainClass", "DomainRecord", "GroundModel", "check_registers", "domain_class", "domain_record",
           "domain_source", "import_configured_module", "import_module_of", "module_digest", "register_domain",
           "registered_domains",
           "require_domain", "trusted_modules"]


def domain_class(name: str) -> DomainClass:
    """The domain class of that name (any registered one)."""
    return domain_record(name).domain_class
