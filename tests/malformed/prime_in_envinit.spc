# expect: 4:10: primed variable e' in ENVINIT: primes (next values) are
ENV: e;
SYS: x;
ENVINIT: e';
