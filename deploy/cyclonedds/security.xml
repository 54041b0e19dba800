<?xml version="1.0" encoding="UTF-8"?>
<!-- SPDX-License-Identifier: Apache-2.0 -->
<!-- DDS Security of a trackbench bench for a Cyclone DDS program that is not one of ours
     (ddsperf, a viewer of its own, a test probe): the files tb-security made, the identity
     named by TB_SECURITY_IDENTITY. trackbench's own programs need no such file: they set the
     same as participant properties (docs/security.md). Use beside the network file:
       TB_SECURITY_DIR=/etc/trackbench/security TB_SECURITY_IDENTITY=viewer \
       CYCLONEDDS_URI=file://$PWD/deploy/cyclonedds/loopback.xml,file://$PWD/deploy/cyclonedds/security.xml
     TB_DDS_SECURITY_LIBDIR: where Cyclone's libdds_security_*.so are (Debian 12 default below). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <Security>
      <Authentication>
        <Library path="${TB_DDS_SECURITY_LIBDIR:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_auth.so"
                 initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:${TB_SECURITY_DIR:-/etc/trackbench/security}/ca/identity_ca.pem</IdentityCA>
        <IdentityCertificate>file:${TB_SECURITY_DIR:-/etc/trackbench/security}/identities/${TB_SECURITY_IDENTITY:-viewer}/cert.pem</IdentityCertificate>
        <PrivateKey>file:${TB_SECURITY_DIR:-/etc/trackbench/security}/identities/${TB_SECURITY_IDENTITY:-viewer}/key.pem</PrivateKey>
      </Authentication>
      <Cryptographic>
        <Library path="${TB_DDS_SECURITY_LIBDIR:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_crypto.so"
                 initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
      <AccessControl>
        <Library path="${TB_DDS_SECURITY_LIBDIR:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_ac.so"
                 initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>file:${TB_SECURITY_DIR:-/etc/trackbench/security}/ca/permissions_ca.pem</PermissionsCA>
        <Governance>file:${TB_SECURITY_DIR:-/etc/trackbench/security}/governance.p7s</Governance>
        <Permissions>file:${TB_SECURITY_DIR:-/etc/trackbench/security}/identities/${TB_SECURITY_IDENTITY:-viewer}/permissions.p7s</Permissions>
      </AccessControl>
    </Security>
  </Domain>
</CycloneDDS>
