# expect: 4:22: ENVTRANS may not use the next value x' of system variable
ENV: e;
SYS: x;
ENVTRANS: [] (e' <-> x');
