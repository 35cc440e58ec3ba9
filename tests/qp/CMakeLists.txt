aakd_test(test_qp_dense SOURCES test_qp_dense.cpp ipopt_qp_oracle.cpp LIBS aakd_optimizer PkgConfig::IPOPT LABELS unit)
aakd_test(test_qp_mpc SOURCES test_qp_mpc.cpp ipopt_qp_oracle.cpp LIBS aakd_optimizer PkgConfig::IPOPT LABELS unit)
