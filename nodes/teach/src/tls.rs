//! HTTPS for a page on the lab's network, with the classroom's certificates.
//!
//! A page bound to an address other than loopback is reached across the lab's network, where
//! anyone can read plain HTTP, the page's token included. It is then served over TLS with the
//! certificate `braco classroom init --page-host NAME` gives each person (signed by the
//! classroom's CA, naming the lab PCs' addresses or names, good for a server and a client),
//! which the person's Zenoh configuration already holds. The browser is shown the CA that
//! every configuration trusts (`ca.pem`, to install once per lab PC).
//!
//! Who may drive the page: the token (as on loopback), or a client certificate of the same
//! classroom whose name is the page's own (the person the page's certificate names): alice's
//! certificate opens alice's page without a token, bob's does not. A certificate is asked
//! for, not required, so a browser without one still gets the page and uses the token.
//!
//! A plain HTTP request on the TLS port is answered in plain HTTP, once, with where the page
//! is (`https://…`), and nothing else is read from it.

use std::sync::Arc;

use rustls::pki_types::{pem::PemObject, CertificateDer, PrivateKeyDer};
use x509_parser::{extensions::GeneralName, prelude::FromDer};

/// The PEM texts of a page's identity.
#[derive(Clone)]
pub struct PageIdentity {
    /// The page's certificate (and any chain after it).
    pub cert_pem: String,
    /// Its private key.
    pub key_pem: String,
    /// The classroom's CA, which signs the client certificates taken.
    pub ca_pem: String,
}

impl PageIdentity {
    /// Checks that it can serve a page, before anything starts: the names it serves it by.
    pub fn check(&self) -> Result<Vec<String>, TlsError> {
        Tls::new(self).map(|t| t.names)
    }
}

impl std::fmt::Debug for PageIdentity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // Never the key.
        f.debug_struct("PageIdentity").finish_non_exhaustive()
    }
}

/// Why a certificate cannot serve the page.
#[derive(Debug, thiserror::Error)]
pub enum TlsError {
    /// A PEM text that does not parse.
    #[error("the page's {what}: {reason}")]
    Pem {
        /// Which of the three.
        what: &'static str,
        /// rustls's words.
        reason: String,
    },
    /// The certificate names no host, or is not good for a server.
    #[error("the certificate of `{owner}` is not a page's ({reason}): make the classroom with `braco classroom init … --page-host NAME`, NAME the lab PCs' address or name (a `*.domain` too), and start the page with that configuration")]
    NotAPage {
        /// Its common name.
        owner: String,
        /// What it lacks.
        reason: String,
    },
    /// rustls refused the certificate, the key or the CA.
    #[error("the page's TLS: {0}")]
    Rustls(String),
}

/// A page's TLS: its acceptor, and whose page it is.
pub(crate) struct Tls {
    pub(crate) acceptor: tokio_rustls::TlsAcceptor,
    /// The common name of the page's certificate: a client certificate with this name drives it.
    pub(crate) owner: String,
    /// The host names and addresses its certificate carries (the printed URL uses the first).
    pub(crate) names: Vec<String>,
}

/// The common name of a DER certificate.
pub(crate) fn common_name(der: &[u8]) -> Option<String> {
    let (_, cert) = x509_parser::certificate::X509Certificate::from_der(der).ok()?;
    let cn = cert.subject().iter_common_name().next()?.as_str().ok()?.to_string();
    Some(cn)
}

impl Tls {
    /// The acceptor for `id`, checked to be a page's certificate.
    pub(crate) fn new(id: &PageIdentity) -> Result<Tls, TlsError> {
        let pem = |what, e: rustls::pki_types::pem::Error| TlsError::Pem { what, reason: e.to_string() };
        let chain: Vec<CertificateDer<'static>> =
            CertificateDer::pem_slice_iter(id.cert_pem.as_bytes()).collect::<Result<_, _>>().map_err(|e| pem("certificate", e))?;
        let first = chain.first().ok_or(TlsError::Pem { what: "certificate", reason: "no certificate in it".into() })?;
        let key = PrivateKeyDer::from_pem_slice(id.key_pem.as_bytes()).map_err(|e| pem("private key", e))?;
        let cas: Vec<CertificateDer<'static>> =
            CertificateDer::pem_slice_iter(id.ca_pem.as_bytes()).collect::<Result<_, _>>().map_err(|e| pem("CA", e))?;
        let (owner, names) = page_names(first)?;
        let provider = Arc::new(ring_provider());
        let mut roots = rustls::RootCertStore::empty();
        for ca in cas {
            roots.add(ca).map_err(|e| TlsError::Rustls(format!("the classroom's CA: {e}")))?;
        }
        let clients = rustls::server::WebPkiClientVerifier::builder_with_provider(Arc::new(roots), provider.clone())
            .allow_unauthenticated()
            .build()
            .map_err(|e| TlsError::Rustls(e.to_string()))?;
        let mut config = rustls::ServerConfig::builder_with_provider(provider)
            .with_safe_default_protocol_versions()
            .map_err(|e| TlsError::Rustls(e.to_string()))?
            .with_client_cert_verifier(clients)
            .with_single_cert(chain, key)
            .map_err(|e| TlsError::Rustls(e.to_string()))?;
        config.alpn_protocols = vec![b"http/1.1".to_vec()];
        Ok(Tls { acceptor: tokio_rustls::TlsAcceptor::from(Arc::new(config)), owner, names })
    }
}

/// The owner and the host names of a certificate that can serve a page; else what it lacks.
fn page_names(der: &CertificateDer<'_>) -> Result<(String, Vec<String>), TlsError> {
    let (_, cert) = x509_parser::certificate::X509Certificate::from_der(der)
        .map_err(|e| TlsError::Pem { what: "certificate", reason: e.to_string() })?;
    let owner = cert.subject().iter_common_name().next().and_then(|c| c.as_str().ok()).unwrap_or("").to_string();
    let not_a_page = |reason: &str| TlsError::NotAPage { owner: owner.clone(), reason: reason.to_string() };
    let server = cert.extended_key_usage().ok().flatten().is_some_and(|u| u.value.server_auth || u.value.any);
    if !server {
        return Err(not_a_page("it is good for a client only"));
    }
    let names: Vec<String> = cert
        .subject_alternative_name()
        .ok()
        .flatten()
        .map(|san| {
            san.value
                .general_names
                .iter()
                .filter_map(|n| match n {
                    GeneralName::DNSName(d) => Some(d.to_string()),
                    GeneralName::IPAddress(b) => match b.len() {
                        4 => Some(std::net::Ipv4Addr::from(<[u8; 4]>::try_from(*b).ok()?).to_string()),
                        16 => Some(std::net::Ipv6Addr::from(<[u8; 16]>::try_from(*b).ok()?).to_string()),
                        _ => None,
                    },
                    _ => None,
                })
                .collect()
        })
        .unwrap_or_default();
    if names.is_empty() {
        return Err(not_a_page("it names no host"));
    }
    Ok((owner, names))
}

/// rustls on ring, the provider zenoh's TLS link builds (aws-lc-rs, which rustls now prefers
/// for its post-quantum key exchange, would add a C build to every cold build).
#[allow(deprecated)]
fn ring_provider() -> rustls::crypto::CryptoProvider {
    rustls::crypto::ring::default_provider()
}

/// The first byte of a TLS connection (a handshake record); anything else is plain text.
pub(crate) const HANDSHAKE: u8 = 0x16;

#[cfg(test)]
mod tests {
    use super::*;
    use rcgen::{BasicConstraints, CertificateParams, DnType, ExtendedKeyUsagePurpose, IsCa, Issuer, KeyPair};

    /// A classroom's CA, and a person's certificate from it for `names` with `usage`.
    fn person(names: &[&str], usage: &[ExtendedKeyUsagePurpose]) -> PageIdentity {
        let mut ca = CertificateParams::new(Vec::<String>::new()).unwrap();
        ca.distinguished_name.push(DnType::CommonName, "braco classroom test");
        ca.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
        let ca_key = KeyPair::generate().unwrap();
        let ca_pem = ca.self_signed(&ca_key).unwrap().pem();
        let issuer = Issuer::new(ca, ca_key);
        let mut p = CertificateParams::new(names.iter().map(|n| n.to_string()).collect::<Vec<_>>()).unwrap();
        p.distinguished_name.push(DnType::CommonName, "alice");
        p.extended_key_usages = usage.to_vec();
        let key = KeyPair::generate().unwrap();
        let cert = p.signed_by(&key, &issuer).unwrap();
        PageIdentity { cert_pem: cert.pem(), key_pem: key.serialize_pem(), ca_pem }
    }

    #[test]
    fn a_persons_page_certificate_serves_the_page_by_its_names_for_its_owner() {
        let id = person(&["10.0.0.7", "*.lab.example"], &[ExtendedKeyUsagePurpose::ClientAuth, ExtendedKeyUsagePurpose::ServerAuth]);
        let tls = Tls::new(&id).unwrap();
        assert_eq!(tls.owner, "alice");
        assert_eq!(tls.names, ["10.0.0.7", "*.lab.example"]);
    }

    #[test]
    fn a_client_only_certificate_or_one_without_a_host_is_refused_saying_how_to_make_one() {
        let client = person(&[], &[ExtendedKeyUsagePurpose::ClientAuth]);
        let e = Tls::new(&client).err().unwrap().to_string();
        assert!(e.contains("`alice`") && e.contains("good for a client only") && e.contains("--page-host"), "{e}");
        let nameless = person(&[], &[ExtendedKeyUsagePurpose::ServerAuth]);
        assert!(Tls::new(&nameless).err().unwrap().to_string().contains("names no host"));
        let broken = PageIdentity { key_pem: "not a key".into(), ..client };
        assert!(Tls::new(&broken).err().unwrap().to_string().contains("private key"));
    }
}
