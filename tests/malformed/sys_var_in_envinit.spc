# expect: 4:14: ENVINIT may mention only environment variables, found
ENV: e;
SYS: x;
ENVINIT: e & x;
