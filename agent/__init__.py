"""What the actors run and the learner trains, with no processes and no transport: the typed config (`config`),
the networks (`nets`: R = f(g(x_i), g(x_j)) with a ResNet-18 g, the policy CNN and the SMB Transformer policies of
eqs. 2-4 and 7-9), the Scene Memory Buffer with its novelty rule (eq. 1) and memory graph G_t (`memory`), the
intrinsic and oracle rewards (eqs. 5, 6, 10, 11: `rewards`), the run's model set (`models`) and one batched agent
step (`step`)."""
