# Mutual TLS material from cert-manager (https://cert-manager.io, v1 API; install it in the cluster first):
# a self-signed Issuer signs one CA Certificate; a CA Issuer on that CA signs one Certificate per service (server
# AND client auth: the in-pod health probe uses it as its client certificate) and the orchestrator's client
# certificate for its calls to the inner services. Each Secret (tls.crt, tls.key, ca.crt) is mounted at
# /etc/exs2d/tls of its pod (/etc/exs2d/tls-client for the orchestrator's client certificate).
#
# Names: the orchestrator dials dns:///<service>:<port> in its own namespace, so the short Service name is the
# name it verifies; the in-pod probes dial 127.0.0.1 with --tls_server_name=localhost. Add
# <service>.<namespace>.svc names in an overlay if clients use those.
#
# Renewal: cert-manager renews 30 days before the 90-day expiry and the kubelet refreshes the mounted files, but
# the servers read their PEM files at start: restart the workloads after a renewal (kubectl rollout restart), or
# run a reloader that does.
#
# Without cert-manager: create the same Secrets by hand (docs/deployment.md, "Security": deploy/certs/exs2d-certs
# and kubectl create secret generic ... --type=kubernetes.io/tls) and apply the rendered overlay without this
# file's objects: kubectl kustomize deploy/k8s/overlays/sim | deploy/k8s/without-cert-manager | kubectl apply -f -
apiVersion: cert-manager.io/v1
kind: Issuer
metadata:
  name: exs2d-selfsigned
  labels:
    app.kubernetes.io/component: tls
spec:
  selfSigned: {}
---
apiVersion: cert-manager.io/v1
kind: Certificate
metadata:
  name: exs2d-ca
  labels:
    app.kubernetes.io/component: tls
spec:
  isCA: true
  commonName: exs2d-ca
  secretName: exs2d-ca
  duration: 87600h    # 10 years; only the CA Issuer below reads this Secret
  privateKey:
    algorithm: ECDSA
    size: 256
  issuerRef:
    group: cert-manager.io
    kind: Issuer
    name: exs2d-selfsigned
---
apiVersion: cert-manager.io/v1
kind: Issuer
metadata:
  name: exs2d-ca
  labels:
    app.kubernetes.io/component: tls
spec:
  ca:
    secretName: exs2d-ca
---
# The orchestrator server (and its in-pod health probe's client certificate).
apiVersion: cert-manager.io/v1
kind: Certificate
metadata:
  name: orchestrator-tls
  labels:
    app.kubernetes.io/component: tls
spec:
  secretName: exs2d-orchestrator-tls
  commonName: orchestrator
  dnsNames:
    - orchestrator
    - localhost
  ipAddresses:
    - 127.0.0.1
  duration: 2160h      # 90 days
  renewBefore: 720h    # 30 days
  privateKey:
    algorithm: ECDSA
    size: 256
    rotationPolicy: Always
  usages:
    - server auth
    - client auth
    - digital signature
    - key encipherment
  issuerRef:
    group: cert-manager.io
    kind: Issuer
    name: exs2d-ca
---
# The coordinator server (and its in-pod health probe's client certificate).
apiVersion: cert-manager.io/v1
kind: Certificate
metadata:
  name: coordinator-tls
  labels:
    app.kubernetes.io/component: tls
spec:
  secretName: exs2d-coordinator-tls
  commonName: coordinator
  dnsNames:
    - coordinator
    - localhost
  ipAddresses:
    - 127.0.0.1
  duration: 2160h      # 90 days
  renewBefore: 720h    # 30 days
  privateKey:
    algorithm: ECDSA
    size: 256
    rotationPolicy: Always
  usages:
    - server auth
    - client auth
    - digital signature
    - key encipherment
  issuerRef:
    group: cert-manager.io
    kind: Issuer
    name: exs2d-ca
---
# The grounding server (and its in-pod health probe's client certificate).
apiVersion: cert-manager.io/v1
kind: Certificate
metadata:
  name: grounding-tls
  labels:
    app.kubernetes.io/component: tls
spec:
  secretName: exs2d-grounding-tls
  commonName: grounding
  dnsNames:
    - grounding
    - localhost
  ipAddresses:
    - 127.0.0.1
  duration: 2160h      # 90 days
  renewBefore: 720h    # 30 days
  privateKey:
    algorithm: ECDSA
    size: 256
    rotationPolicy: Always
  usages:
    - server auth
    - client auth
    - digital signature
    - key encipherment
  issuerRef:
    group: cert-manager.io
    kind: Issuer
    name: exs2d-ca
---
# The subtask-generator server (and its in-pod health probe's client certificate).
apiVersion: cert-manager.io/v1
kind: Certificate
metadata:
  name: subtask-generator-tls
  labels:
    app.kubernetes.io/component: tls
spec:
  secretName: exs2d-subtask-generator-tls
  commonName: subtask-generator
  dnsNames:
    - subtask-generator
    - localhost
  ipAddresses:
    - 127.0.0.1
  duration: 2160h      # 90 days
  renewBefore: 720h    # 30 days
  privateKey:
    algorithm: ECDSA
    size: 256
    rotationPolicy: Always
  usages:
    - server auth
    - client auth
    - digital signature
    - key encipherment
  issuerRef:
    group: cert-manager.io
    kind: Issuer
    name: exs2d-ca
---
# The arm-gateway server (and its in-pod health probe's client certificate).
apiVersion: cert-manager.io/v1
kind: Certificate
metadata:
  name: arm-gateway-tls
  labels:
    app.kubernetes.io/component: tls
spec:
  secretName: exs2d-arm-gateway-tls
  commonName: arm-gateway
  dnsNames:
    - arm-gateway
    - arm-gateway-0.arm-gateway
    - localhost
  ipAddresses:
    - 127.0.0.1
  duration: 2160h      # 90 days
  renewBefore: 720h    # 30 days
  privateKey:
    algorithm: ECDSA
    size: 256
    rotationPolicy: Always
  usages:
    - server auth
    - client auth
    - digital signature
    - key encipherment
  issuerRef:
    group: cert-manager.io
    kind: Issuer
    name: exs2d-ca
---
# The orchestrator's client certificate for its calls to the four inner services.
apiVersion: cert-manager.io/v1
kind: Certificate
metadata:
  name: orchestrator-client-tls
  labels:
    app.kubernetes.io/component: tls
spec:
  secretName: exs2d-orchestrator-client-tls
  commonName: orchestrator-client
  duration: 2160h      # 90 days
  renewBefore: 720h    # 30 days
  privateKey:
    algorithm: ECDSA
    size: 256
    rotationPolicy: Always
  usages:
    - client auth
    - digital signature
    - key encipherment
  issuerRef:
    group: cert-manager.io
    kind: Issuer
    name: exs2d-ca
