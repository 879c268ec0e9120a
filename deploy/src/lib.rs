//! Deployment tools for worlds spread over several machines
//! (`deploy/README.md`), apart from the runtime so that the world authority
//! links no TLS stack:
//!
//! - [`router`]: zenoh's own router, embedded (`env-server router`);
//! - [`acl`]: access-control and credential files for a manifest's
//!   agents (`env-server acl`);
//! - [`tunnel`] (with [`tls`]): mutual TLS between hosts around zenoh's TCP
//!   links, and the certificates it needs (`env-server tunnel`);
//! - [`new_file`]: files that must not exist yet (secrets are never
//!   overwritten).

pub mod acl;
pub mod error;
pub mod new_file;
pub mod router;
pub mod tls;
pub mod tunnel;
