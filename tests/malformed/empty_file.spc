# expect: 1:1: no variables declared: declare at least one variable in

