# Hand finding on synthetic flat shapes with known answers, and identities over time.
gausshand_add_test(hands_test SOURCES hand_finder_test.cc identity_test.cc DEPS gausshand::hands)
