#include "common/server/test/test_service.h"

#include "absl/time/time.h"

namespace exs2d::testing {

using exs2d::common::test::v1::BlockRequest;
using exs2d::common::test::v1::BlockResponse;
using exs2d::common::test::v1::CountRequest;
using exs2d::common::test::v1::CountResponse;
using exs2d::common::test::v1::EchoRequest;
using exs2d::common::test::v1::EchoResponse;
using exs2d::common::test::v1::FlakyRequest;
using exs2d::common::test::v1::FlakyResponse;
using exs2d::common::test::v1::SumRequest;
using exs2d::common::test::v1::SumResponse;

grpc::Status TestServiceImpl::Echo(grpc::ServerContext* /*context*/, const EchoRequest* request,
                                   EchoResponse* response) {
  ++handled_calls_;
  last_unknown_field_bytes_ = request->GetReflection()->GetUnknownFields(*request).SpaceUsedExcludingSelfLong();
  response->set_message(request->message());
  response->set_server_id(server_id_);
  return grpc::Status::OK;
}

grpc::Status TestServiceImpl::Block(grpc::ServerContext* context, const BlockRequest* /*request*/,
                                    BlockResponse* response) {
  ++handled_calls_;
  if (!block_entered_.HasBeenNotified()) block_entered_.Notify();
  // The sync API has no cancellation callback: look at the flag between bounded waits.
  while (!block_release_.WaitForNotificationWithTimeout(absl::Milliseconds(20))) {
    if (context->IsCancelled()) return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled while blocked");
  }
  response->set_released(true);
  return grpc::Status::OK;
}

grpc::Status TestServiceImpl::FlakyIdempotent(grpc::ServerContext* /*context*/, const FlakyRequest* request,
                                              FlakyResponse* response) {
  ++handled_calls_;
  const int attempt = ++idempotent_attempts_;
  if (attempt <= request->fail_first()) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "flaky");
  response->set_attempt(attempt);
  return grpc::Status::OK;
}

grpc::Status TestServiceImpl::FlakyNonIdempotent(grpc::ServerContext* /*context*/,
                                                 const FlakyRequest* request, FlakyResponse* response) {
  ++handled_calls_;
  const int attempt = ++non_idempotent_attempts_;
  if (attempt <= request->fail_first()) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "flaky");
  response->set_attempt(attempt);
  return grpc::Status::OK;
}

grpc::Status TestServiceImpl::Count(grpc::ServerContext* /*context*/, const CountRequest* request,
                                    grpc::ServerWriter<CountResponse>* writer) {
  ++handled_calls_;
  for (int i = 1; i <= request->count(); ++i) {
    CountResponse response;
    response.set_value(i);
    if (!writer->Write(response)) break;
  }
  return grpc::Status::OK;
}

grpc::Status TestServiceImpl::Sum(grpc::ServerContext* /*context*/, grpc::ServerReader<SumRequest>* reader,
                                  SumResponse* response) {
  ++handled_calls_;
  SumRequest request;
  int total = 0;
  while (reader->Read(&request)) total += request.value();
  response->set_total(total);
  return grpc::Status::OK;
}

}  // namespace exs2d::testing
