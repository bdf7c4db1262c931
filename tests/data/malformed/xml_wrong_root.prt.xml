<nori/>
