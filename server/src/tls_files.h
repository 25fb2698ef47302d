// TlsFiles: the server's certificate chain and private key (PEM), read once from --tls-cert and
// --tls-key and handed to both front ends (Beast's HTTPS/WSS and gRPC's TLS credentials), so that
// both serve the same identity and a bad file is named once, before anything listens.
#pragma once

#include "dextwin/sim/core/error.h"

#include <filesystem>
#include <string>

namespace dextwin::server {

struct TlsFiles {
  std::string cert_path, key_path;  // for messages
  std::string cert_pem;             // the chain: the server's certificate first
  std::string key_pem;
  bool enabled() const { return !cert_pem.empty(); }
};

// Both paths or neither; each file must hold PEM of its kind ("--tls-key FILE: no PEM private
// key"). Whether the key matches the certificate is checked by the TLS library when the server
// starts (HttpServer::create).
sim::Result<TlsFiles> loadTlsFiles(const std::filesystem::path& cert,
                                   const std::filesystem::path& key);

}  // namespace dextwin::server
