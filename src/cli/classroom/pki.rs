//! The classroom's certificates: one certificate authority made for the classroom, a
//! certificate for each room's router and one for each person, all signed by it (rcgen).
//!
//! - The CA's private key is never written: it signs everything in one `braco classroom
//!   init` run and is dropped. Nobody can make another certificate this classroom trusts, and
//!   a new run (a new CA) makes every earlier file useless: that is how a classroom is renewed
//!   and how a student is revoked.
//! - A router's certificate names the router's address (IP or DNS name, the subject
//!   alternative name the lab PCs check) and `router-<room>` (its common name, the subject the
//!   other rooms' routers know it by). It serves both ways: listening, and connecting to
//!   the rooms before it.
//! - A person's certificate has their login as its common name: Zenoh's access control binds
//!   it to their rules (`cert_common_names`), beside their user name, so that a stolen
//!   password alone is not enough. With `--page-host`, it also serves their teach page over
//!   HTTPS on the lab's network, by those names (`braco-teach`'s `tls`).
//!
//! Keys are ECDSA P-256 (rcgen's default); the links speak TLS 1.3 (Zenoh requires it with
//! client certificates).

use base64::Engine as _;
use rcgen::{BasicConstraints, CertificateParams, DnType, ExtendedKeyUsagePurpose, IsCa, Issuer, KeyPair, KeyUsagePurpose};

/// A certificate and its private key, PEM.
pub(crate) struct Identity {
    pub cert_pem: String,
    pub key_pem: String,
}

/// A classroom's certificate authority, alive for one `init` run.
pub(crate) struct Authority {
    issuer: Issuer<'static, KeyPair>,
    /// The CA certificate, PEM: what every configuration trusts.
    pub cert_pem: String,
    /// Its common name, `braco classroom <id>`.
    pub name: String,
    /// The validity of every certificate it signs, its own included.
    pub not_before: time::OffsetDateTime,
    pub not_after: time::OffsetDateTime,
}

/// Common name of the CA: `braco classroom <id>`, where the id tells classrooms apart.
pub(crate) const CA_NAME: &str = "braco classroom";

impl Authority {
    /// A new CA whose certificates are valid from `not_before` for `days` days.
    pub(crate) fn new(classroom_id: &str, not_before: time::OffsetDateTime, days: u32) -> anyhow::Result<Self> {
        let not_after = not_before + time::Duration::days(i64::from(days));
        let name = format!("{CA_NAME} {classroom_id}");
        let mut params = CertificateParams::new(Vec::<String>::new())?;
        params.distinguished_name.push(DnType::CommonName, name.clone());
        params.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
        params.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign, KeyUsagePurpose::DigitalSignature];
        params.not_before = not_before;
        params.not_after = not_after;
        let key = KeyPair::generate()?;
        let cert = params.self_signed(&key)?;
        Ok(Authority { issuer: Issuer::new(params, key), cert_pem: cert.pem(), name, not_before, not_after })
    }

    /// A router's certificate: `names` are its addresses (IP or DNS), `common_name` its
    /// identity to the other routers.
    pub(crate) fn router(&self, common_name: &str, names: &[String]) -> anyhow::Result<Identity> {
        self.issue(common_name, names, &[ExtendedKeyUsagePurpose::ServerAuth, ExtendedKeyUsagePurpose::ClientAuth])
    }

    /// A person's certificate, their login as its common name: a client's; with `page_hosts`
    /// (addresses, names, `*.domain`), also their teach page's, as a server by those names.
    pub(crate) fn person(&self, login: &str, page_hosts: &[String]) -> anyhow::Result<Identity> {
        if page_hosts.is_empty() {
            return self.issue(login, &[], &[ExtendedKeyUsagePurpose::ClientAuth]);
        }
        self.issue(login, page_hosts, &[ExtendedKeyUsagePurpose::ClientAuth, ExtendedKeyUsagePurpose::ServerAuth])
    }

    fn issue(&self, common_name: &str, names: &[String], usage: &[ExtendedKeyUsagePurpose]) -> anyhow::Result<Identity> {
        let mut params = CertificateParams::new(names.to_vec())?;
        params.distinguished_name.push(DnType::CommonName, common_name);
        params.key_usages = vec![KeyUsagePurpose::DigitalSignature];
        params.extended_key_usages = usage.to_vec();
        params.not_before = self.not_before;
        params.not_after = self.not_after;
        params.use_authority_key_identifier_extension = true;
        let key = KeyPair::generate()?;
        let cert = params.signed_by(&key, &self.issuer)?;
        Ok(Identity { cert_pem: cert.pem(), key_pem: key.serialize_pem() })
    }
}

/// Base64 of a PEM text: how Zenoh's `…_base64` settings hold a file inline.
pub(crate) fn base64(pem: &str) -> String {
    base64::engine::general_purpose::STANDARD.encode(pem.as_bytes())
}

/// The PEM text back from a `…_base64` setting.
pub(crate) fn unbase64(text: &str) -> anyhow::Result<String> {
    let bytes = base64::engine::general_purpose::STANDARD.decode(text.trim())?;
    Ok(String::from_utf8(bytes)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn certificates_name_their_holder_and_chain_to_the_classroom() {
        let ca = Authority::new("test", time::OffsetDateTime::now_utc(), 30).unwrap();
        let router = ca.router("router-a", &["10.0.0.1".into(), "lab.example".into()]).unwrap();
        let alice = ca.person("alice", &[]).unwrap();
        let (_, ca_der) = x509_parser::pem::parse_x509_pem(ca.cert_pem.as_bytes()).unwrap();
        let ca_cert = ca_der.parse_x509().unwrap();
        for (id, cn) in [(&router, "router-a"), (&alice, "alice")] {
            let (_, pem) = x509_parser::pem::parse_x509_pem(id.cert_pem.as_bytes()).unwrap();
            let cert = pem.parse_x509().unwrap();
            assert_eq!(cert.subject().iter_common_name().next().unwrap().as_str().unwrap(), cn);
            cert.verify_signature(Some(ca_cert.public_key())).expect("not signed by the classroom's CA");
            assert!(id.key_pem.contains("PRIVATE KEY"));
        }
        let other = Authority::new("other", time::OffsetDateTime::now_utc(), 30).unwrap();
        let (_, o) = x509_parser::pem::parse_x509_pem(other.cert_pem.as_bytes()).unwrap();
        let (_, a) = x509_parser::pem::parse_x509_pem(alice.cert_pem.as_bytes()).unwrap();
        assert!(a.parse_x509().unwrap().verify_signature(Some(o.parse_x509().unwrap().public_key())).is_err());
        assert_eq!(unbase64(&base64(&alice.cert_pem)).unwrap(), alice.cert_pem);
    }
}
