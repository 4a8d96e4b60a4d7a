# whole-program tests are added here by the solver issue
