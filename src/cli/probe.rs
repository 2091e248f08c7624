//! Why a session could not open, in words: when Zenoh cannot connect, braco tries the
//! connection itself once, as Zenoh's TLS link makes it, with the configuration's own
//! certificates, and says what the other end answered (a router that speaks TLS to a plain
//! `tcp/` configuration, a router certificate from another classroom or expired, a
//! certificate of ours the router refused).
//!
//! Written here because Zenoh reports all of these as "unable to connect"; the handshake
//! itself is rustls's, on the same ring provider.

use std::{sync::Arc, time::Duration};

use rustls::{
    client::danger::{HandshakeSignatureValid, ServerCertVerified, ServerCertVerifier},
    pki_types::{pem::PemObject, CertificateDer, PrivateKeyDer, ServerName, UnixTime},
    CertificateError, DigitallySignedStruct, SignatureScheme,
};
use serde_json::Value;
use tokio::{io::AsyncReadExt, net::TcpStream};

/// How long one try may take.
const PATIENCE: Duration = Duration::from_secs(3);

/// The TLS settings of a configuration file (`transport/link/tls`), inline or as files.
#[derive(Default)]
struct TlsFiles {
    ca: Option<String>,
    cert: Option<String>,
    key: Option<String>,
    mtls: bool,
}

impl TlsFiles {
    fn from(config: &Value) -> TlsFiles {
        let tls = config.pointer("/transport/link/tls").cloned().unwrap_or(Value::Null);
        let read = |name: &str| -> Option<String> {
            if let Some(b) = tls.get(format!("{name}_base64")).and_then(Value::as_str) {
                return super::classroom::pki::unbase64(b).ok();
            }
            tls.get(name).and_then(Value::as_str).and_then(|f| std::fs::read_to_string(f).ok())
        };
        TlsFiles {
            ca: read("root_ca_certificate"),
            cert: read("connect_certificate"),
            key: read("connect_private_key"),
            mtls: tls.get("enable_mtls").and_then(Value::as_bool).unwrap_or(false),
        }
    }
}

/// What went wrong connecting to `endpoints`, if a try finds out; `config`: the
/// configuration file as JSON, when there is one.
pub(super) async fn explain(endpoints: &[String], config: Option<&Value>) -> Option<String> {
    let tls = config.map(TlsFiles::from).unwrap_or_default();
    for e in endpoints.iter().take(3) {
        let e = e.split(['#', '?']).next().unwrap_or(e);
        let Some((proto, address)) = e.split_once('/') else { continue };
        let found = match proto {
            "tcp" => tokio::time::timeout(PATIENCE, plain_to_tls(address)).await.ok().flatten(),
            "tls" => tokio::time::timeout(PATIENCE * 2, tls_refused(address, &tls)).await.ok().flatten(),
            _ => None,
        };
        if found.is_some() {
            return found;
        }
    }
    None
}

/// A `tcp/` endpoint where a TLS router listens.
async fn plain_to_tls(address: &str) -> Option<String> {
    let stream = TcpStream::connect(address).await.ok()?;
    let config = rustls::ClientConfig::builder_with_provider(provider())
        .with_safe_default_protocol_versions()
        .ok()?
        .dangerous()
        .with_custom_certificate_verifier(Arc::new(AnyCertificate))
        .with_no_client_auth();
    let name = server_name(address)?;
    // A TLS router answers a TLS hello (even one it then refuses); a Zenoh TCP router closes.
    let speaks_tls = match tokio_rustls::TlsConnector::from(Arc::new(config)).connect(name, stream).await {
        Ok(_) => true,
        Err(e) => tls_error(&e).is_some(),
    };
    speaks_tls.then(|| {
        format!(
            "the router at {address} speaks TLS, and this configuration connects to it with plain tcp/: use the configuration file `braco classroom init` wrote for you (its endpoints start with tls/)"
        )
    })
}

/// A `tls/` endpoint whose handshake fails with this configuration's files.
async fn tls_refused(address: &str, files: &TlsFiles) -> Option<String> {
    let mut roots = rustls::RootCertStore::empty();
    let Some(ca) = &files.ca else {
        return Some(format!(
            "this configuration has no CA to check the router at {address} with (transport/link/tls/root_ca_certificate_base64): use the configuration file `braco classroom init` wrote for you"
        ));
    };
    for c in CertificateDer::pem_slice_iter(ca.as_bytes()).flatten() {
        if let Err(e) = roots.add(c) {
            return Some(format!(
                "the CA in this configuration is not a usable certificate ({e}): use the file `braco classroom init` wrote for you"
            ));
        }
    }
    if let Some(cert) = &files.cert {
        if let Some(problem) = own_certificate_problem(cert) {
            return Some(problem);
        }
    }
    let builder = rustls::ClientConfig::builder_with_provider(provider())
        .with_protocol_versions(&[&rustls::version::TLS13])
        .ok()?
        .with_root_certificates(roots);
    let config = match (&files.cert, &files.key, files.mtls) {
        (Some(c), Some(k), true) => {
            let chain: Vec<CertificateDer<'_>> = CertificateDer::pem_slice_iter(c.as_bytes()).flatten().collect();
            let key = PrivateKeyDer::from_pem_slice(k.as_bytes()).ok()?;
            builder.with_client_auth_cert(chain, key).ok()?
        }
        _ => builder.with_no_client_auth(),
    };
    let stream = TcpStream::connect(address).await.ok()?;
    let host = address.rsplit_once(':').map(|(h, _)| h).unwrap_or(address);
    let name = server_name(address)?;
    match tokio_rustls::TlsConnector::from(Arc::new(config)).connect(name, stream).await {
        Ok(mut s) => {
            // TLS 1.3: the router judges our certificate after our side is done; a refusal
            // comes as an alert on the first read. Silence means it took the certificate.
            let mut byte = [0u8; 1];
            match tokio::time::timeout(Duration::from_millis(1500), s.read(&mut byte)).await {
                Ok(Err(e)) => tls_error(&e).map(|e| refused_ours(address, e)),
                _ => None,
            }
        }
        Err(e) => tls_error(&e).map(|e| match e {
            rustls::Error::InvalidCertificate(CertificateError::UnknownIssuer | CertificateError::BadSignature) => format!(
                "the router at {address} has a certificate of another classroom than this configuration's: this file is from another classroom, or from an earlier `braco classroom init`; ask the teacher for the current one"
            ),
            rustls::Error::InvalidCertificate(CertificateError::Expired | CertificateError::ExpiredContext { .. }) => format!(
                "the router at {address} has an expired certificate: the teacher renews the classroom with a new `braco classroom init`"
            ),
            rustls::Error::InvalidCertificate(
                CertificateError::NotValidForName | CertificateError::NotValidForNameContext { .. },
            ) => format!(
                "the router's certificate is not for {host}: connect to the address the classroom was made for (`braco classroom init --router-host`)"
            ),
            rustls::Error::AlertReceived(_) => refused_ours(address, e),
            other => format!("the TLS handshake with the router at {address} failed: {other}"),
        }),
    }
}

fn refused_ours(address: &str, e: &rustls::Error) -> String {
    format!(
        "the router at {address} refused this configuration's certificate ({e}): it is from another classroom, or from an earlier `braco classroom init`; ask the teacher for the current file"
    )
}

/// The rustls error inside an I/O error.
fn tls_error(e: &std::io::Error) -> Option<&rustls::Error> {
    e.get_ref().and_then(|r| r.downcast_ref::<rustls::Error>())
}

/// Our own certificate, expired or not yet valid.
fn own_certificate_problem(pem: &str) -> Option<String> {
    let (_, p) = x509_parser::pem::parse_x509_pem(pem.as_bytes()).ok()?;
    let cert = p.parse_x509().ok()?;
    let v = cert.validity();
    let now = time::OffsetDateTime::now_utc();
    let (from, until) = (v.not_before.to_datetime(), v.not_after.to_datetime());
    if now > until {
        Some(format!(
            "this configuration's certificate expired on {}: ask the teacher for a renewed file (a new `braco classroom init`)",
            until.date()
        ))
    } else if now < from {
        Some(format!("this configuration's certificate is valid only from {}", from.date()))
    } else {
        None
    }
}

fn server_name(address: &str) -> Option<ServerName<'static>> {
    let host = address.rsplit_once(':').map(|(h, _)| h).unwrap_or(address).trim_matches(['[', ']']);
    ServerName::try_from(host.to_string()).ok()
}

/// ring, the provider Zenoh's TLS link uses (its hello is the one the router sees). rustls
/// deprecates it for lacking post-quantum key exchange, which only its aws-lc-rs provider
/// has, a C build braco does not take on for a diagnosis.
#[allow(deprecated)]
fn provider() -> Arc<rustls::crypto::CryptoProvider> {
    Arc::new(rustls::crypto::ring::default_provider())
}

/// Takes any certificate: only to learn whether the other end speaks TLS at all.
#[derive(Debug)]
struct AnyCertificate;

impl ServerCertVerifier for AnyCertificate {
    fn verify_server_cert(
        &self,
        _: &CertificateDer<'_>,
        _: &[CertificateDer<'_>],
        _: &ServerName<'_>,
        _: &[u8],
        _: UnixTime,
    ) -> Result<ServerCertVerified, rustls::Error> {
        Ok(ServerCertVerified::assertion())
    }
    fn verify_tls12_signature(
        &self,
        _: &[u8],
        _: &CertificateDer<'_>,
        _: &DigitallySignedStruct,
    ) -> Result<HandshakeSignatureValid, rustls::Error> {
        Ok(HandshakeSignatureValid::assertion())
    }
    fn verify_tls13_signature(
        &self,
        message: &[u8],
        cert: &CertificateDer<'_>,
        dss: &DigitallySignedStruct,
    ) -> Result<HandshakeSignatureValid, rustls::Error> {
        // The same (no) check as TLS 1.2's: only the handshake's outcome is wanted.
        self.verify_tls12_signature(message, cert, dss)
    }
    fn supported_verify_schemes(&self) -> Vec<SignatureScheme> {
        provider().signature_verification_algorithms.supported_schemes()
    }
}
