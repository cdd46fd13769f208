#include "common/server/test/test_certificates.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"

namespace exs2d::testing {
namespace {

absl::Status Run(const std::string& command) {
  const std::string quiet = absl::StrCat(command, " >/dev/null 2>&1");
  if (std::system(quiet.c_str()) != 0) return absl::InternalError(absl::StrCat("command failed: ", command));
  return absl::OkStatus();
}

// A P-256 key and a certificate signed by `ca` (or self-signed when ca is empty).
absl::Status MakeCertificate(const std::string& dir, const std::string& name, const std::string& subject,
                             const std::string& ca, const std::string& extensions) {
  const std::string key = absl::StrCat(dir, "/", name, ".key");
  const std::string cert = absl::StrCat(dir, "/", name, ".crt");
  if (ca.empty()) {
    return Run(
        absl::StrCat("openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 2",
                     " -subj '", subject, "' -keyout ", key, " -out ", cert));
  }
  const std::string csr = absl::StrCat(dir, "/", name, ".csr");
  const std::string ext = absl::StrCat(dir, "/", name, ".ext");
  if (absl::Status s = WriteTextFile(ext, extensions); !s.ok()) return s;
  if (absl::Status s = Run(absl::StrCat("openssl req -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes",
                                        " -subj '", subject, "' -keyout ", key, " -out ", csr));
      !s.ok()) {
    return s;
  }
  return Run(absl::StrCat("openssl x509 -req -days 2 -in ", csr, " -CA ", dir, "/", ca, ".crt -CAkey ", dir,
                          "/", ca, ".key -CAcreateserial -out ", cert, " -extfile ", ext));
}

}  // namespace

absl::StatusOr<std::string> ReadTextFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return absl::InternalError(absl::StrCat("cannot read ", path));
  std::stringstream contents;
  contents << file.rdbuf();
  return contents.str();
}

absl::Status WriteTextFile(const std::string& path, const std::string& contents) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file << contents;
  if (!file) return absl::InternalError(absl::StrCat("cannot write ", path));
  return absl::OkStatus();
}

absl::StatusOr<TestCertificates> MakeTestCertificates(const std::string& directory) {
  if (absl::Status s = Run(absl::StrCat("mkdir -p ", directory)); !s.ok()) return s;
  const std::string server_ext =
      "basicConstraints=CA:FALSE\nkeyUsage=digitalSignature,keyEncipherment\n"
      "extendedKeyUsage=serverAuth\nsubjectAltName=IP:127.0.0.1,DNS:localhost\n";
  const std::string client_ext =
      "basicConstraints=CA:FALSE\nkeyUsage=digitalSignature,keyEncipherment\nextendedKeyUsage=clientAuth\n";
  for (const absl::Status& s : {
           MakeCertificate(directory, "ca", "/CN=exs2d-test-ca", "", ""),
           MakeCertificate(directory, "server", "/CN=localhost", "ca", server_ext),
           MakeCertificate(directory, "client", "/CN=exs2d-test-client", "ca", client_ext),
           MakeCertificate(directory, "peer_client", "/CN=exs2d-test-peer", "ca", client_ext),
           MakeCertificate(directory, "san_client", "/CN=exs2d-test-san-cn", "ca",
                           client_ext + "subjectAltName=DNS:exs2d-test-san\n"),
           MakeCertificate(directory, "other_ca", "/CN=exs2d-other-ca", "", ""),
           MakeCertificate(directory, "other_client", "/CN=exs2d-intruder", "other_ca", client_ext),
       }) {
    if (!s.ok()) return s;
  }
  TestCertificates certs;
  certs.ca_cert = directory + "/ca.crt";
  certs.server_cert = directory + "/server.crt";
  certs.server_key = directory + "/server.key";
  certs.client_cert = directory + "/client.crt";
  certs.client_key = directory + "/client.key";
  certs.peer_client_cert = directory + "/peer_client.crt";
  certs.peer_client_key = directory + "/peer_client.key";
  certs.san_client_cert = directory + "/san_client.crt";
  certs.san_client_key = directory + "/san_client.key";
  certs.other_ca_cert = directory + "/other_ca.crt";
  certs.other_client_cert = directory + "/other_client.crt";
  certs.other_client_key = directory + "/other_client.key";
  return certs;
}

}  // namespace exs2d::testing
