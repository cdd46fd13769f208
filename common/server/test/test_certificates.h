// A throw-away PKI made with the openssl command line at test time: a CA, a server certificate for
// 127.0.0.1 / localhost (subjectAltName), client certificates (CN exs2d-test-client; CN exs2d-test-peer; CN
// exs2d-test-san-cn with DNS subjectAltName exs2d-test-san), and a second CA that signed nothing we trust.
#ifndef EXS2D_COMMON_SERVER_TEST_TEST_CERTIFICATES_H_
#define EXS2D_COMMON_SERVER_TEST_TEST_CERTIFICATES_H_

#include <string>

#include "absl/status/statusor.h"

namespace exs2d::testing {

struct TestCertificates {
  std::string ca_cert;  // paths to PEM files
  std::string server_cert;
  std::string server_key;
  std::string client_cert;
  std::string client_key;
  std::string peer_client_cert;  // another caller the CA trusts
  std::string peer_client_key;
  std::string san_client_cert;  // a caller named by its subjectAltName
  std::string san_client_key;
  std::string other_ca_cert;      // a CA unrelated to the others
  std::string other_client_cert;  // signed by other_ca
  std::string other_client_key;
};

// Writes the files under `directory` (created if needed). INTERNAL if openssl fails.
absl::StatusOr<TestCertificates> MakeTestCertificates(const std::string& directory);

// The whole file; INTERNAL if unreadable.
absl::StatusOr<std::string> ReadTextFile(const std::string& path);

// Writes `contents` to `path`; INTERNAL on failure.
absl::Status WriteTextFile(const std::string& path, const std::string& contents);

}  // namespace exs2d::testing

#endif  // EXS2D_COMMON_SERVER_TEST_TEST_CERTIFICATES_H_
