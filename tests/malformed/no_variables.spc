# expect: 3:1: no variables declared: declare at least one variable in
ENV: ;
SYS: ;
SYSINIT: True;
