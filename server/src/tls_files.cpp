#include "tls_files.h"

#include <fstream>
#include <sstream>

namespace dextwin::server {
namespace {

constexpr std::size_t kMaxPemBytes = 1u << 20;

sim::Result<std::string> readPem(const char* flag, const std::filesystem::path& path,
                                 std::string_view kind, std::string_view what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return sim::Error{std::string(flag) + " " + path.string() + ": cannot be read"};
  std::ostringstream text;
  text << in.rdbuf();
  std::string pem = std::move(text).str();
  if (pem.size() > kMaxPemBytes) {
    return sim::Error{std::string(flag) + " " + path.string() + ": larger than 1 MiB"};
  }
  // "-----BEGIN CERTIFICATE-----", "-----BEGIN PRIVATE KEY-----", "-----BEGIN EC PRIVATE KEY-----"
  const std::size_t begin = pem.find("-----BEGIN ");
  const std::size_t end = begin == std::string::npos ? begin : pem.find("-----", begin + 11);
  if (end == std::string::npos ||
      std::string_view(pem).substr(begin + 11, end - begin - 11).find(kind) == std::string::npos) {
    return sim::Error{std::string(flag) + " " + path.string() + ": no PEM " + std::string(what)};
  }
  return pem;
}

}  // namespace

sim::Result<TlsFiles> loadTlsFiles(const std::filesystem::path& cert,
                                   const std::filesystem::path& key) {
  if (cert.empty() != key.empty()) {
    return sim::Error{cert.empty() ? "--tls-key " + key.string() + ": needs --tls-cert too"
                                   : "--tls-cert " + cert.string() + ": needs --tls-key too"};
  }
  TlsFiles out;
  if (cert.empty()) return out;
  auto cert_pem = readPem("--tls-cert", cert, "CERTIFICATE", "certificate");
  if (!cert_pem) return cert_pem.error();
  auto key_pem = readPem("--tls-key", key, "PRIVATE KEY", "private key");
  if (!key_pem) return key_pem.error();
  out.cert_path = cert.string();
  out.key_path = key.string();
  out.cert_pem = std::move(cert_pem).value();
  out.key_pem = std::move(key_pem).value();
  return out;
}

}  // namespace dextwin::server
