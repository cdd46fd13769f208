// TestService implementation for the runtime tests (server and client): echo, a call that blocks until the
// test releases it, calls that fail with UNAVAILABLE a chosen number of times, and streaming calls.
//
// Thread-safety: all methods are thread-safe.
#ifndef EXS2D_COMMON_SERVER_TEST_TEST_SERVICE_H_
#define EXS2D_COMMON_SERVER_TEST_TEST_SERVICE_H_

#include <atomic>
#include <cstddef>
#include <string>

#include "absl/synchronization/notification.h"
#include "server_test.grpc.pb.h"

namespace exs2d::testing {

class TestServiceImpl final : public exs2d::common::test::v1::TestService::Service {
 public:
  explicit TestServiceImpl(std::string server_id = "server") : server_id_(std::move(server_id)) {}

  // Notified when a Block call has entered the handler.
  absl::Notification& block_entered() { return block_entered_; }
  // Lets every Block call return OK.
  void ReleaseBlocked() { block_release_.Notify(); }
  // Calls that reached the handlers (auth failures never do).
  int handled_calls() const { return handled_calls_.load(); }
  // Bytes of unknown fields the last Echo request carried when it reached the handler.
  size_t last_unknown_field_bytes() const { return last_unknown_field_bytes_.load(); }
  int idempotent_attempts() const { return idempotent_attempts_.load(); }
  int non_idempotent_attempts() const { return non_idempotent_attempts_.load(); }

  grpc::Status Echo(grpc::ServerContext* context, const exs2d::common::test::v1::EchoRequest* request,
                    exs2d::common::test::v1::EchoResponse* response) override;
  grpc::Status Block(grpc::ServerContext* context, const exs2d::common::test::v1::BlockRequest* request,
                     exs2d::common::test::v1::BlockResponse* response) override;
  grpc::Status FlakyIdempotent(grpc::ServerContext* context,
                               const exs2d::common::test::v1::FlakyRequest* request,
                               exs2d::common::test::v1::FlakyResponse* response) override;
  grpc::Status FlakyNonIdempotent(grpc::ServerContext* context,
                                  const exs2d::common::test::v1::FlakyRequest* request,
                                  exs2d::common::test::v1::FlakyResponse* response) override;
  grpc::Status Count(grpc::ServerContext* context, const exs2d::common::test::v1::CountRequest* request,
                     grpc::ServerWriter<exs2d::common::test::v1::CountResponse>* writer) override;
  grpc::Status Sum(grpc::ServerContext* context,
                   grpc::ServerReader<exs2d::common::test::v1::SumRequest>* reader,
                   exs2d::common::test::v1::SumResponse* response) override;

 private:
  const std::string server_id_;
  absl::Notification block_entered_;
  absl::Notification block_release_;
  std::atomic<int> handled_calls_{0};
  std::atomic<size_t> last_unknown_field_bytes_{0};
  std::atomic<int> idempotent_attempts_{0};
  std::atomic<int> non_idempotent_attempts_{0};
};

}  // namespace exs2d::testing

#endif  // EXS2D_COMMON_SERVER_TEST_TEST_SERVICE_H_
