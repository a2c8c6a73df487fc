# expect: 5:1: second ENVINIT section (ENVINIT may appear only once; the
ENV: e;
SYS: x;
ENVINIT: e;
ENVINIT: !e;
