//! The mutual-TLS material of `env-server tunnel`: PEM files read into
//! rustls configurations (TLS 1.3 only, ring as the crypto, each side
//! verifying the other against one certificate authority), and `tunnel
//! certs`, which issues that authority and its hosts' certificates.
//!
//! Every tunnel end holds one certificate, used both as a server's (towards
//! the ends that dial it) and as a client's (towards the ends it dials), so
//! each is issued for both uses.

use crate::error::{Error, Result};
use rustls::pki_types::pem::PemObject;
use rustls::pki_types::{CertificateDer, PrivateKeyDer};
use rustls::server::WebPkiClientVerifier;
use rustls::{ClientConfig, RootCertStore, ServerConfig};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// One tunnel end's files: its certificate (chain), its private key and the
/// authority its peers' certificates must chain to.
#[derive(Debug, Clone)]
pub struct TlsFiles {
    pub cert: PathBuf,
    pub key: PathBuf,
    pub ca: PathBuf,
}

fn refused(path: &Path, why: impl std::fmt::Display) -> Error {
    Error::usage(format!("{}: {why}", path.display()))
}

/// The certificates of a PEM file, at least one.
fn pem_certificates(path: &Path) -> Result<Vec<CertificateDer<'static>>> {
    let certs = CertificateDer::pem_file_iter(path)
        .and_then(|it| it.collect::<std::result::Result<Vec<_>, _>>())
        .map_err(|e| refused(path, format!("not a PEM certificate file: {e}")))?;
    if certs.is_empty() {
        return Err(refused(path, "holds no certificate"));
    }
    Ok(certs)
}

/// ring: a small C build, where aws-lc (rustls' default, with the
/// post-quantum key exchange ring lacks, hence the deprecation) is a large
/// one. X25519 and AES-GCM are what the tunnel needs today.
#[allow(deprecated)]
fn provider() -> Arc<rustls::crypto::CryptoProvider> {
    Arc::new(rustls::crypto::ring::default_provider())
}

impl TlsFiles {
    fn chain(&self) -> Result<Vec<CertificateDer<'static>>> {
        pem_certificates(&self.cert)
    }

    fn private_key(&self) -> Result<PrivateKeyDer<'static>> {
        PrivateKeyDer::from_pem_file(&self.key).map_err(|e| refused(&self.key, format!("not a PEM private key: {e}")))
    }

    fn roots(&self) -> Result<Arc<RootCertStore>> {
        let mut roots = RootCertStore::empty();
        for c in pem_certificates(&self.ca)? {
            roots.add(c).map_err(|e| refused(&self.ca, format!("not a usable authority: {e}")))?;
        }
        Ok(Arc::new(roots))
    }

    /// The accepting end's: it presents its certificate and requires one
    /// from the authority of every client.
    pub fn server(&self) -> Result<Arc<ServerConfig>> {
        let verifier = WebPkiClientVerifier::builder_with_provider(self.roots()?, provider())
            .build()
            .map_err(|e| refused(&self.ca, e))?;
        let config = ServerConfig::builder_with_provider(provider())
            .with_protocol_versions(&[&rustls::version::TLS13])
            .map_err(|e| Error::usage(format!("TLS: {e}")))?
            .with_client_cert_verifier(verifier)
            .with_single_cert(self.chain()?, self.private_key()?)
            .map_err(|e| refused(&self.key, format!("does not match {}: {e}", self.cert.display())))?;
        Ok(Arc::new(config))
    }

    /// The dialling end's: it verifies the server against the authority and
    /// the name it dials, and presents its own certificate.
    pub fn client(&self) -> Result<Arc<ClientConfig>> {
        let config = ClientConfig::builder_with_provider(provider())
            .with_protocol_versions(&[&rustls::version::TLS13])
            .map_err(|e| Error::usage(format!("TLS: {e}")))?
            .with_root_certificates(self.roots()?)
            .with_client_auth_cert(self.chain()?, self.private_key()?)
            .map_err(|e| refused(&self.key, format!("does not match {}: {e}", self.cert.display())))?;
        Ok(Arc::new(config))
    }
}

/// The files `tunnel certs` keeps in its directory.
pub const CA_CERT: &str = "ca.pem";
pub const CA_KEY: &str = "ca.key";

/// What [`issue`] wrote.
#[derive(Debug)]
pub struct Issued {
    /// Whether the authority was made now (else an existing one signed).
    pub new_ca: bool,
    pub files: Vec<PathBuf>,
}

fn cert_error(e: rcgen::Error) -> Error {
    Error::usage(format!("cannot issue the certificate: {e}"))
}

/// Issues a certificate, valid for `days` from now and for both TLS uses,
/// to each name (a DNS name, or an IP address, that dialling ends will
/// check) as `NAME.pem` and `NAME.key` in `dir`, signed by the authority
/// there (`ca.pem`, `ca.key`), which is made first if `dir` has none.
/// Nothing existing is overwritten.
pub fn issue(dir: &Path, names: &[String], days: u32) -> Result<Issued> {
    use rcgen::{CertificateParams, DnType, ExtendedKeyUsagePurpose, Issuer, KeyPair, KeyUsagePurpose};
    if names.is_empty() {
        return Err(Error::usage("name at least one host to issue a certificate to"));
    }
    for n in names {
        if n.is_empty() || n.contains(['/', '\\']) || n.starts_with('.') || n == "ca" {
            return Err(Error::usage(format!("`{n}` cannot name a certificate file")));
        }
        for ext in ["pem", "key"] {
            let p = dir.join(format!("{n}.{ext}"));
            if p.exists() {
                return Err(refused(&p, "exists already; choose another name or directory"));
            }
        }
    }
    std::fs::create_dir_all(dir).map_err(Error::io("create", dir))?;
    let now = time::OffsetDateTime::now_utc();
    let validity = |p: &mut CertificateParams| {
        // A day's slack for clocks that disagree.
        p.not_before = now - time::Duration::days(1);
        p.not_after = now + time::Duration::days(i64::from(days.max(1)));
    };
    let (ca_cert, ca_key) = (dir.join(CA_CERT), dir.join(CA_KEY));
    let mut files = Vec::new();
    let new_ca = !ca_cert.exists();
    if new_ca {
        if ca_key.exists() {
            return Err(refused(&ca_key, format!("exists without {CA_CERT}")));
        }
        let key = KeyPair::generate().map_err(cert_error)?;
        let mut p = ca_params();
        validity(&mut p);
        let cert = p.self_signed(&key).map_err(cert_error)?;
        crate::new_file::create(&ca_key, &key.serialize_pem(), true)?;
        crate::new_file::create(&ca_cert, &cert.pem(), false)?;
        files.extend([ca_cert.clone(), ca_key.clone()]);
    }
    let key_pem = std::fs::read_to_string(&ca_key).map_err(Error::io("read", &ca_key))?;
    let key = KeyPair::from_pem(&key_pem).map_err(|e| refused(&ca_key, format!("not a private key: {e}")))?;
    // The authority's name and key are all a signature needs; rebuilding
    // its parameters spares a certificate parser. An authority not made
    // here fails the check below instead of yielding unusable files.
    let issuer = Issuer::new(ca_params(), key);
    for n in names {
        let key = KeyPair::generate().map_err(cert_error)?;
        let mut p = CertificateParams::new(vec![n.clone()]).map_err(cert_error)?;
        p.distinguished_name.push(DnType::CommonName, n.as_str());
        p.key_usages = vec![KeyUsagePurpose::DigitalSignature];
        p.extended_key_usages = vec![ExtendedKeyUsagePurpose::ServerAuth, ExtendedKeyUsagePurpose::ClientAuth];
        validity(&mut p);
        let cert = p.signed_by(&key, &issuer).map_err(cert_error)?;
        verify(&ca_cert, cert.der())?;
        let (c, k) = (dir.join(format!("{n}.pem")), dir.join(format!("{n}.key")));
        crate::new_file::create(&k, &key.serialize_pem(), true)?;
        crate::new_file::create(&c, &cert.pem(), false)?;
        files.extend([c, k]);
    }
    Ok(Issued { new_ca, files })
}

/// The authority's parameters, the same each time (see [`issue`]).
fn ca_params() -> rcgen::CertificateParams {
    use rcgen::{BasicConstraints, DnType, IsCa, KeyUsagePurpose};
    let mut p = rcgen::CertificateParams::default();
    p.distinguished_name = rcgen::DistinguishedName::new();
    p.distinguished_name.push(DnType::CommonName, "empathy runtime tunnel authority");
    p.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
    p.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
    p
}

/// Checks a new certificate against the authority as a tunnel end will.
fn verify(ca: &Path, cert: &CertificateDer<'_>) -> Result<()> {
    let files = TlsFiles { cert: PathBuf::new(), key: PathBuf::new(), ca: ca.to_path_buf() };
    let verifier =
        WebPkiClientVerifier::builder_with_provider(files.roots()?, provider()).build().map_err(|e| refused(ca, e))?;
    verifier
        .verify_client_cert(cert, &[], rustls::pki_types::UnixTime::now())
        .map_err(|e| refused(ca, format!("did not make this certificate ({e}); use a directory of its own")))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("tls-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    fn files(dir: &Path, name: &str) -> TlsFiles {
        TlsFiles { cert: dir.join(format!("{name}.pem")), key: dir.join(format!("{name}.key")), ca: dir.join(CA_CERT) }
    }

    #[test]
    fn issued_certificates_load_as_both_ends_and_a_second_issue_uses_the_same_authority() {
        let d = scratch("issue");
        let first = issue(&d, &["router-a".into()], 30).expect("issue");
        assert!(first.new_ca && first.files.len() == 4);
        let ca = std::fs::read(d.join(CA_CERT)).expect("ca");
        let second = issue(&d, &["127.0.0.6".into()], 30).expect("issue again");
        assert!(!second.new_ca && second.files.len() == 2);
        assert_eq!(std::fs::read(d.join(CA_CERT)).expect("ca"), ca, "the authority is kept");
        for n in ["router-a", "127.0.0.6"] {
            files(&d, n).server().expect("server config");
            files(&d, n).client().expect("client config");
        }
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(d.join("router-a.key")).expect("key").permissions().mode();
        assert_eq!(mode & 0o077, 0, "private keys are the owner's only");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn nothing_is_overwritten_and_bad_names_and_files_are_refused() {
        let d = scratch("refuse");
        issue(&d, &["a".into()], 1).expect("issue");
        let again = issue(&d, &["a".into()], 1).expect_err("exists");
        assert!(again.to_string().contains("exists already"), "{again}");
        for bad in ["", "x/y", "ca", ".hidden"] {
            assert!(issue(&d, &[bad.into()], 1).is_err(), "{bad:?}");
        }
        assert!(issue(&d, &[], 1).is_err());
        // A key that is not the certificate's, and files that are not PEM.
        let wrong = TlsFiles { key: d.join(CA_KEY), ..files(&d, "a") };
        assert!(wrong.server().expect_err("mismatch").to_string().contains("does not match"));
        let not_pem = TlsFiles { ca: d.join("a.key"), ..files(&d, "a") };
        assert!(not_pem.client().is_err());
        let missing = TlsFiles { cert: d.join("nope.pem"), ..files(&d, "a") };
        assert!(missing.server().expect_err("missing").to_string().contains("nope.pem"));
        // Another authority's certificate beside this one's key.
        let other = scratch("other");
        issue(&other, &["b".into()], 1).expect("issue");
        std::fs::copy(other.join(CA_CERT), d.join(CA_CERT)).expect("copy");
        let foreign = issue(&d, &["c".into()], 1).expect_err("not this key's authority");
        assert!(foreign.to_string().contains("did not make"), "{foreign}");
        let _ = std::fs::remove_dir_all(&d);
        let _ = std::fs::remove_dir_all(&other);
    }
}
