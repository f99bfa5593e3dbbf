#!/usr/bin/env python3
# Table bytes per node size from a brick cache file (format 2): which 4^3 / 8^3 ... node
# layout the explosion would need. Usage: brick-table-node-sizes.py CACHE.bricks DX DY DZ (needs numpy)
import struct, glob, sys, numpy as np
f=sys.argv[1]; dims=tuple(int(x) for x in sys.argv[2:5])
fh=open(f,'rb'); hdr=fh.read(4096)
hoff,hcnt,noff,ncnt=struct.unpack_from('<4Q',hdr,72)
fh.seek(noff); nodes=np.frombuffer(fh.read(ncnt*4),dtype=np.uint32)
fh.seek(hoff); H=np.frombuffer(fh.read(hcnt*56),dtype=np.uint8).reshape(-1,56)
nonempty_h=np.any(H!=H[0],axis=1)
nd=[(d+3)//4 for d in dims]
dense=np.zeros((nd[2]*4,nd[1]*4,nd[0]*4),dtype=bool)
for n in np.nonzero(nodes)[0]:
    first=nodes[n]
    nx=n%nd[0]; ny=(n//nd[0])%nd[1]; nz=n//(nd[0]*nd[1])
    dense[nz*4:nz*4+4,ny*4:ny*4+4,nx*4:nx*4+4]=nonempty_h[first:first+64].reshape(4,4,4)
dense=dense[:dims[2],:dims[1],:dims[0]]
print("non-empty bricks", dense.sum(), "of", dense.size)
for s in (1,2,4,8,16):
    pz=[(-d)%s for d in dense.shape]
    D=np.pad(dense,[(0,p) for p in pz])
    Z,Y,X=D.shape
    occ=D.reshape(Z//s,s,Y//s,s,X//s,s).any(axis=(1,3,5))
    stored=occ.sum(); total=occ.size
    b=total*4+(stored+1)*s**3*56
    print(f"| {s}^3 | {stored} of {total} | {b/2**20:.2f} MiB |")
print(f"dense {dense.size*56/2**20:.2f} MiB")
