# Generated protobuf/gRPC libraries, one per package.
